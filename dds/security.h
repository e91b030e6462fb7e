#pragma once
/// @file
/// DDS Security for a participant: the six files of the OMG DDS Security builtin plugins
/// (docs/security.md), checked with OpenSSL before Fast DDS sees them, and turned into the
/// participant QoS properties that switch Fast DDS 2.9's builtin plugins on:
///   authentication  builtin.PKI-DH              identity_ca, certificate, private_key
///   access control  builtin.Access-Permissions  permissions_ca, governance, permissions
///   cryptography    builtin.AES-GCM-GMAC        (keys from the authentication handshake)
///
/// A participant with no file set is an ordinary one. Set all six or none. The same
/// struct is the graph file's `security:` section (stages/dds/security_section.h), the
/// `security_*` parameters of DdsPublish and DdsSubscribe, the `--identity-ca ...` flags of
/// `vtpipe echo` and `vtpipe topics`, and SubscriberOptions::security (subscriber.h).
/// Relative paths are relative to the working directory.

#include <compare>
#include <functional>
#include <string>
#include <string_view>

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

namespace vtp::dds {

struct SecurityConfig {
  std::string identity_ca;     ///< PEM X.509 certificate of the identity CA
  std::string certificate;     ///< this participant's PEM certificate, signed by identity_ca
  std::string private_key;     ///< its PEM private key, unencrypted
  std::string permissions_ca;  ///< PEM X.509 certificate of the permissions CA
  std::string governance;      ///< domain governance XML, S/MIME-signed by permissions_ca
  std::string permissions;     ///< this participant's permissions XML, signed likewise

  /// Any file set: the participant is a secure one (then all six must be).
  bool enabled() const;
  auto operator<=>(const SecurityConfig&) const = default;
};

/// One file of SecurityConfig: its key in the graph file's `security:` section, the
/// DdsPublish/DdsSubscribe parameter that carries it, and the CLI flag.
struct SecurityKey {
  std::string_view key;          ///< "identity_ca"
  std::string_view stage_param;  ///< "security_identity_ca"
  std::string_view flag;         ///< "--identity-ca"
  std::string SecurityConfig::*member;
  std::string_view doc;
};

inline constexpr SecurityKey kSecurityKeys[] = {
    {"identity_ca", "security_identity_ca", "--identity-ca", &SecurityConfig::identity_ca,
     "DDS Security: PEM certificate of the identity CA (docs/security.md)"},
    {"certificate", "security_certificate", "--certificate", &SecurityConfig::certificate,
     "DDS Security: this participant's PEM certificate, signed by the identity CA"},
    {"private_key", "security_private_key", "--private-key", &SecurityConfig::private_key,
     "DDS Security: the certificate's PEM private key (unencrypted)"},
    {"permissions_ca", "security_permissions_ca", "--permissions-ca",
     &SecurityConfig::permissions_ca, "DDS Security: PEM certificate of the permissions CA"},
    {"governance", "security_governance", "--governance", &SecurityConfig::governance,
     "DDS Security: governance XML, S/MIME-signed by the permissions CA"},
    {"permissions", "security_permissions", "--permissions", &SecurityConfig::permissions,
     "DDS Security: this participant's permissions XML, S/MIME-signed by the permissions CA"},
};

/// How a check names the field of a file: from the file's SecurityKey.
using SecurityFieldName = std::function<std::string(const SecurityKey&)>;
/// "security.identity_ca": the graph file's section (the default).
std::string SectionFieldName(const SecurityKey& key);
/// "security_identity_ca": a DdsPublish/DdsSubscribe parameter.
std::string StageFieldName(const SecurityKey& key);
/// "--identity-ca": a command-line flag.
std::string FlagFieldName(const SecurityKey& key);

/// Checks `config` as Fast DDS will use it, so that a bad file is a clear error now
/// rather than a participant that silently fails to match. Throws ConfigError whose field
/// is `name(key)` and whose message names the file and what is wrong with it:
///   - some files set, others not (the missing one is named);
///   - a file missing or unreadable (with the system's reason);
///   - a certificate that does not parse, is expired (notAfter passed) or not yet valid;
///   - the certificate not signed by identity_ca, the private key not the certificate's;
///   - governance or permissions not an S/MIME document signed by permissions_ca.
/// Does nothing when !config.enabled().
void CheckSecurityFiles(const SecurityConfig& config,
                        const SecurityFieldName& name = SectionFieldName);

/// Checks `config` (CheckSecurityFiles, field names as in the graph file) and adds the
/// builtin plugins' properties ("dds.sec.auth.plugin" = "builtin.PKI-DH", ...) with the
/// files as absolute file:// URIs. Does nothing when !config.enabled().
void AddSecurityProperties(const SecurityConfig& config,
                           eprosima::fastdds::dds::DomainParticipantQos& qos);

/// The files `vtpipe security init DIR` writes for `participant` (docs/security.md):
/// DIR/identity_ca.pem, DIR/permissions_ca.pem, DIR/governance.p7s and
/// DIR/participants/<participant>/{cert.pem, key.pem, permissions.p7s}.
SecurityConfig SecurityConfigInDir(const std::string& dir, const std::string& participant);

/// Declares the six `security_*` parameters of a DDS stage's params (DdsPublish,
/// DdsSubscribe) in its Visit.
template <class V>
void VisitSecurityParams(V& v, SecurityConfig& config) {
  for (const SecurityKey& key : kSecurityKeys) v(key.stage_param, config.*key.member, key.doc);
}

}  // namespace vtp::dds
