#include "dds/security.h"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>

#include "pipeline/config_error.h"

namespace vtp::dds {
namespace {

template <auto Free>
struct Deleter {
  template <class T>
  void operator()(T* p) const {
    Free(p);
  }
};
using Bio = std::unique_ptr<BIO, Deleter<BIO_free_all>>;
using X509Ptr = std::unique_ptr<X509, Deleter<X509_free>>;
using KeyPtr = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY_free>>;
using Pkcs7Ptr = std::unique_ptr<PKCS7, Deleter<PKCS7_free>>;
using StorePtr = std::unique_ptr<X509_STORE, Deleter<X509_STORE_free>>;

const SecurityKey& KeyOf(std::string SecurityConfig::*member) {
  for (const SecurityKey& key : kSecurityKeys) {
    if (key.member == member) return key;
  }
  throw std::logic_error("not a SecurityConfig file");
}

/// The first OpenSSL error queued (then the queue is cleared), or "".
std::string OpenSslReason() {
  const unsigned long code = ERR_get_error();
  ERR_clear_error();
  if (code == 0) return "";
  char text[256];
  ERR_error_string_n(code, text, sizeof text);
  return std::string(" (OpenSSL: ") + text + ")";
}

/// Checks the files of one SecurityConfig, throwing ConfigError named by `name_`.
class FileChecker {
 public:
  FileChecker(const SecurityConfig& config, const SecurityFieldName& name)
      : config_(config), name_(name) {}

  [[noreturn]] void Fail(std::string SecurityConfig::*member, const std::string& why) const {
    const std::string field = name_(KeyOf(member));
    throw ConfigError(field, field + " = '" + config_.*member + "': " + why);
  }

  /// The file opened for reading, or a failure naming the system's reason.
  Bio Open(std::string SecurityConfig::*member) const {
    const std::string& path = config_.*member;
    if (std::FILE* probe = std::fopen(path.c_str(), "rb")) {
      std::fclose(probe);
    } else {
      Fail(member, std::string("cannot read the file: ") + std::strerror(errno));
    }
    std::error_code error;
    if (std::filesystem::is_directory(path, error)) Fail(member, "is a directory, not a file");
    Bio bio(BIO_new_file(path.c_str(), "rb"));
    if (!bio) Fail(member, "cannot open the file" + OpenSslReason());
    return bio;
  }

  /// A PEM certificate that is valid now.
  X509Ptr Certificate(std::string SecurityConfig::*member) const {
    Bio bio = Open(member);
    X509Ptr cert(PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr));
    if (!cert) Fail(member, "not a PEM X.509 certificate" + OpenSslReason());
    if (X509_cmp_current_time(X509_get0_notAfter(cert.get())) <= 0) {
      Fail(member, "the certificate expired on " + TimeText(X509_get0_notAfter(cert.get())) +
                       " (notAfter)");
    }
    if (X509_cmp_current_time(X509_get0_notBefore(cert.get())) >= 0) {
      Fail(member, "the certificate is not valid before " +
                       TimeText(X509_get0_notBefore(cert.get())) + " (notBefore)");
    }
    return cert;
  }

  KeyPtr PrivateKey(std::string SecurityConfig::*member) const {
    Bio bio = Open(member);
    // An empty passphrase callback: an encrypted key fails here instead of prompting.
    KeyPtr key(PEM_read_bio_PrivateKey(
        bio.get(), nullptr, [](char*, int, int, void*) { return 0; }, nullptr));
    if (!key) Fail(member, "not an unencrypted PEM private key" + OpenSslReason());
    return key;
  }

  /// An S/MIME document whose signature verifies against `ca` (as Fast DDS checks it); its
  /// signed text.
  std::string SignedBy(std::string SecurityConfig::*member, X509* ca) const {
    Bio bio = Open(member);
    BIO* content_raw = nullptr;
    Pkcs7Ptr p7(SMIME_read_PKCS7(bio.get(), &content_raw));
    Bio content(content_raw);
    if (!p7) {
      Fail(member, "not an S/MIME signed document (sign it with `openssl smime -sign -text`)" +
                       OpenSslReason());
    }
    StorePtr store(X509_STORE_new());
    if (!store || X509_STORE_add_cert(store.get(), ca) != 1) {
      Fail(member, "cannot build a certificate store" + OpenSslReason());
    }
    Bio out(BIO_new(BIO_s_mem()));
    if (PKCS7_verify(p7.get(), nullptr, store.get(), content.get(), out.get(), PKCS7_TEXT) != 1) {
      Fail(member, "its signature does not verify against the permissions CA '" +
                       config_.permissions_ca + "'" + OpenSslReason());
    }
    char* data = nullptr;
    const long size = BIO_get_mem_data(out.get(), &data);
    return std::string(data, static_cast<std::size_t>(size));
  }

  /// Fast DDS refuses a participant whose permissions have no grant for its certificate's
  /// subject (compared in RFC 2253 form); said here with the subject it looked for.
  void GrantFor(X509* certificate, const std::string& permissions) const {
    const std::string subject = Rfc2253Subject(certificate);
    const std::string open = "<subject_name>";
    const std::string close = "</subject_name>";
    std::string found;
    for (std::size_t at = permissions.find(open); at != std::string::npos;
         at = permissions.find(open, at + 1)) {
      const std::size_t begin = at + open.size();
      const std::size_t end = permissions.find(close, begin);
      if (end == std::string::npos) break;
      const std::string name = permissions.substr(begin, end - begin);
      if (WithoutBlanks(name) == WithoutBlanks(subject)) return;
      found += (found.empty() ? "" : ", ") + ("'" + name + "'");
    }
    Fail(&SecurityConfig::permissions,
         "no grant for the certificate's subject '" + subject + "' (RFC 2253, as `openssl " +
             "x509 -noout -subject -nameopt RFC2253` prints it); grants: " +
             (found.empty() ? "none" : found));
  }

  void CheckAll() const {
    for (const SecurityKey& key : kSecurityKeys) {
      if ((config_.*key.member).empty()) {
        Fail(key.member,
             "missing: a secure participant needs all six files (identity_ca, certificate, "
             "private_key, permissions_ca, governance, permissions)");
      }
    }
    const X509Ptr identity_ca = Certificate(&SecurityConfig::identity_ca);
    const X509Ptr certificate = Certificate(&SecurityConfig::certificate);
    EVP_PKEY* ca_key = X509_get0_pubkey(identity_ca.get());
    if (ca_key == nullptr || X509_verify(certificate.get(), ca_key) != 1) {
      ERR_clear_error();
      Fail(&SecurityConfig::certificate,
           "the certificate is not signed by the identity CA '" + config_.identity_ca + "'");
    }
    const KeyPtr key = PrivateKey(&SecurityConfig::private_key);
    if (X509_check_private_key(certificate.get(), key.get()) != 1) {
      ERR_clear_error();
      Fail(&SecurityConfig::private_key,
           "the key does not match the certificate '" + config_.certificate + "'");
    }
    const X509Ptr permissions_ca = Certificate(&SecurityConfig::permissions_ca);
    SignedBy(&SecurityConfig::governance, permissions_ca.get());
    GrantFor(certificate.get(), SignedBy(&SecurityConfig::permissions, permissions_ca.get()));
  }

 private:
  static std::string Rfc2253Subject(X509* certificate) {
    Bio bio(BIO_new(BIO_s_mem()));
    if (!bio ||
        X509_NAME_print_ex(bio.get(), X509_get_subject_name(certificate), 0, XN_FLAG_RFC2253) < 0) {
      return "?";
    }
    char* data = nullptr;
    const long size = BIO_get_mem_data(bio.get(), &data);
    return std::string(data, static_cast<std::size_t>(size));
  }

  static std::string WithoutBlanks(const std::string& text) {
    std::string out;
    for (char c : text) {
      if (c != ' ' && c != '\t' && c != '\n' && c != '\r') out += c;
    }
    return out;
  }

  static std::string TimeText(const ASN1_TIME* time) {
    Bio bio(BIO_new(BIO_s_mem()));
    if (!bio || ASN1_TIME_print(bio.get(), time) != 1) return "?";
    char* data = nullptr;
    const long size = BIO_get_mem_data(bio.get(), &data);
    return std::string(data, static_cast<std::size_t>(size));
  }

  const SecurityConfig& config_;
  const SecurityFieldName& name_;
};

std::string FileUri(const std::string& path) {
  return "file://" + std::filesystem::absolute(path).lexically_normal().string();
}

}  // namespace

bool SecurityConfig::enabled() const {
  for (const SecurityKey& key : kSecurityKeys) {
    if (!(this->*key.member).empty()) return true;
  }
  return false;
}

std::string SectionFieldName(const SecurityKey& key) { return "security." + std::string(key.key); }
std::string StageFieldName(const SecurityKey& key) { return std::string(key.stage_param); }
std::string FlagFieldName(const SecurityKey& key) { return std::string(key.flag); }

void CheckSecurityFiles(const SecurityConfig& config, const SecurityFieldName& name) {
  if (!config.enabled()) return;
  ERR_clear_error();
  FileChecker(config, name).CheckAll();
}

void AddSecurityProperties(const SecurityConfig& config,
                           eprosima::fastdds::dds::DomainParticipantQos& qos) {
  if (!config.enabled()) return;
  CheckSecurityFiles(config);
  auto& properties = qos.properties().properties();
  auto add = [&properties](const std::string& name, const std::string& value) {
    properties.emplace_back(name, value);
  };
  const std::string auth = "dds.sec.auth.builtin.PKI-DH.";
  const std::string access = "dds.sec.access.builtin.Access-Permissions.";
  add("dds.sec.auth.plugin", "builtin.PKI-DH");
  add(auth + "identity_ca", FileUri(config.identity_ca));
  add(auth + "identity_certificate", FileUri(config.certificate));
  add(auth + "private_key", FileUri(config.private_key));
  add("dds.sec.access.plugin", "builtin.Access-Permissions");
  add(access + "permissions_ca", FileUri(config.permissions_ca));
  add(access + "governance", FileUri(config.governance));
  add(access + "permissions", FileUri(config.permissions));
  add("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

SecurityConfig SecurityConfigInDir(const std::string& dir, const std::string& participant) {
  const std::filesystem::path root(dir);
  const std::filesystem::path own = root / "participants" / participant;
  return {.identity_ca = (root / "identity_ca.pem").string(),
          .certificate = (own / "cert.pem").string(),
          .private_key = (own / "key.pem").string(),
          .permissions_ca = (root / "permissions_ca.pem").string(),
          .governance = (root / "governance.p7s").string(),
          .permissions = (own / "permissions.p7s").string()};
}

}  // namespace vtp::dds
