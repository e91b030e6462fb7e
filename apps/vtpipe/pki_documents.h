#pragma once
/// @file
/// The texts `vtpipe security init` writes before openssl signs them (docs/security.md):
/// the governance and permissions XML of the OMG DDS Security builtin access control
/// plugin, in the element order Fast DDS 2.9 parses, and the openssl configuration of the
/// certificates' extensions.

#include <ctime>
#include <string>
#include <vector>

namespace vtp::cli {

/// Every domain of the governance and permissions: vtpipe's whole range 0..232.
inline constexpr int kPkiMinDomain = 0;
inline constexpr int kPkiMaxDomain = 232;

/// Domains 0..232: unauthenticated participants refused, joining needs a permissions grant,
/// discovery and liveliness encrypted; every topic ("*") access controlled for reading and
/// writing, its discovery protected, its submessages and payloads encrypted
/// (AES-GCM).
std::string GovernanceXml();

/// A grant for the certificate subject `subject_name` ("CN=a,O=vtpipe") valid from
/// `not_before` to `not_after`, allowing to publish and subscribe the topic expressions
/// `topics` (fnmatch patterns, e.g. "vtp/*") on domains 0..232, denying everything else.
std::string PermissionsXml(const std::string& grant_name, const std::string& subject_name,
                           std::time_t not_before, std::time_t not_after,
                           const std::vector<std::string>& topics);

/// openssl's config: a [req] without prompts and the extension sections `v3_ca`
/// (CA:TRUE, keyCertSign, digitalSignature: the permissions CA also signs S/MIME) and
/// `v3_participant` (end entity, digitalSignature and keyAgreement).
std::string OpensslConfig();

/// "<not_before>" and friends' format: UTC, "2026-12-24T04:00:00".
std::string XmlTime(std::time_t t);

}  // namespace vtp::cli
