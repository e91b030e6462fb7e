// DDS Security's file checks (dds/security.h) against a PKI made by `vtpipe security
// init`: good files become Fast DDS's builtin plugin properties and a participant; a
// missing, unreadable, expired, not-yet-valid or mismatched file is a ConfigError naming
// the field and the file, from the check, the participant, Subscriber<M> and the graph
// file's security: section alike.
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/x509.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "dds/participant.h"
#include "dds/participant_cache.h"
#include "dds/security.h"
#include "dds/subscriber.h"
#include "pipeline/config_error.h"
#include "pipeline/graph.h"
#include "stages/builtin_catalog.h"
#include "vtp/tactile.pb.h"

namespace vtp::dds {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

fs::path Scratch() {
  static const fs::path dir = [] {
    char pattern[] = "/tmp/vtp_security_test.XXXXXX";
    const char* made = mkdtemp(pattern);
    EXPECT_NE(made, nullptr);
    return fs::path(made);
  }();
  return dir;
}

void Init(const std::string& name, const std::string& participants) {
  const std::string command = std::string(VTPIPE_BINARY) + " security init " +
                              (Scratch() / name).string() + " --participants " + participants +
                              " --days 30 > /dev/null 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
}

class SecurityFilesTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    Init("pki", "pub,sub");
    Init("other", "pub");  // another identity CA and permissions CA
  }
  static void TearDownTestSuite() { fs::remove_all(Scratch()); }

  static SecurityConfig Files(const std::string& pki = "pki", const std::string& who = "pub") {
    return SecurityConfigInDir((Scratch() / pki).string(), who);
  }

  /// The ConfigError CheckSecurityFiles throws for `config` (fails the test if none).
  static ConfigError ErrorOf(const SecurityConfig& config,
                             const SecurityFieldName& name = SectionFieldName) {
    try {
      CheckSecurityFiles(config, name);
    } catch (const ConfigError& e) {
      return e;
    }
    ADD_FAILURE() << "no ConfigError";
    return ConfigError("", "");
  }

  /// A P-256 certificate for CN=pub signed by the PKI's identity CA, valid from now +
  /// `from_s` to now + `until_s`, with its key; returns {cert path, key path}.
  static std::pair<std::string, std::string> MakeCertificate(const std::string& name, long from_s,
                                                             long until_s) {
    const fs::path root = Scratch() / "pki";
    std::FILE* file = std::fopen((root / "private" / "identity_ca_key.pem").c_str(), "r");
    EVP_PKEY* ca_key = PEM_read_PrivateKey(file, nullptr, nullptr, nullptr);
    std::fclose(file);
    file = std::fopen((root / "identity_ca.pem").c_str(), "r");
    X509* ca = PEM_read_X509(file, nullptr, nullptr, nullptr);
    std::fclose(file);
    EVP_PKEY* key = EVP_EC_gen("P-256");
    X509* cert = X509_new();
    EXPECT_TRUE(ca_key && ca && key && cert);
    X509_set_version(cert, 2);
    ASN1_INTEGER_set(X509_get_serialNumber(cert), 4242);
    X509_NAME* subject = X509_get_subject_name(cert);
    X509_NAME_add_entry_by_txt(subject, "CN", MBSTRING_ASC,
                               reinterpret_cast<const unsigned char*>("pub"), -1, -1, 0);
    X509_NAME_add_entry_by_txt(subject, "O", MBSTRING_ASC,
                               reinterpret_cast<const unsigned char*>("vtpipe"), -1, -1, 0);
    X509_set_issuer_name(cert, X509_get_subject_name(ca));
    X509_gmtime_adj(X509_getm_notBefore(cert), from_s);
    X509_gmtime_adj(X509_getm_notAfter(cert), until_s);
    X509_set_pubkey(cert, key);
    EXPECT_GT(X509_sign(cert, ca_key, EVP_sha256()), 0);
    const std::string cert_path = (Scratch() / (name + "_cert.pem")).string();
    const std::string key_path = (Scratch() / (name + "_key.pem")).string();
    file = std::fopen(cert_path.c_str(), "w");
    PEM_write_X509(file, cert);
    std::fclose(file);
    file = std::fopen(key_path.c_str(), "w");
    PEM_write_PrivateKey(file, key, nullptr, nullptr, 0, nullptr, nullptr);
    std::fclose(file);
    X509_free(cert);
    X509_free(ca);
    EVP_PKEY_free(key);
    EVP_PKEY_free(ca_key);
    return {cert_path, key_path};
  }
};

std::string PropertyValue(const eprosima::fastdds::dds::DomainParticipantQos& qos,
                          const std::string& name) {
  for (const auto& p : qos.properties().properties()) {
    if (p.name() == name) return p.value();
  }
  return "";
}

TEST_F(SecurityFilesTest, GoodFilesBecomeTheBuiltinPluginProperties) {
  const SecurityConfig files = Files();
  EXPECT_NO_THROW(CheckSecurityFiles(files));
  ParticipantOptions options;
  options.security = files;
  const auto qos = MakeParticipantQos(options);
  EXPECT_EQ(PropertyValue(qos, "dds.sec.auth.plugin"), "builtin.PKI-DH");
  EXPECT_EQ(PropertyValue(qos, "dds.sec.access.plugin"), "builtin.Access-Permissions");
  EXPECT_EQ(PropertyValue(qos, "dds.sec.crypto.plugin"), "builtin.AES-GCM-GMAC");
  EXPECT_EQ(PropertyValue(qos, "dds.sec.auth.builtin.PKI-DH.identity_certificate"),
            "file://" + files.certificate);
  EXPECT_EQ(PropertyValue(qos, "dds.sec.access.builtin.Access-Permissions.permissions"),
            "file://" + files.permissions);
  // Without files: an ordinary participant, no security property at all.
  const auto plain = MakeParticipantQos({});
  for (const auto& p : plain.properties().properties())
    EXPECT_EQ(p.name().rfind("dds.sec.", 0), std::string::npos) << p.name();
}

TEST_F(SecurityFilesTest, FastDdsAcceptsTheFilesAndTheCacheKeepsIdentitiesApart) {
  ParticipantOptions secure{.domain_id = 211, .transport = Transport::kUdp};
  secure.security = Files();
  auto a = SharedParticipant(secure);
  auto b = SharedParticipant(secure);
  EXPECT_EQ(a, b);
  ParticipantOptions other = secure;
  other.security = Files("pki", "sub");
  auto c = SharedParticipant(other);
  auto plain = SharedParticipant({.domain_id = 211, .transport = Transport::kUdp});
  EXPECT_NE(a, c);
  EXPECT_NE(a, plain);
  EXPECT_EQ(SharedParticipantCount(), 3);
}

TEST_F(SecurityFilesTest, MissingFileNamesFieldAndFile) {
  SecurityConfig files = Files();
  files.certificate = (Scratch() / "nowhere" / "cert.pem").string();
  const ConfigError e = ErrorOf(files);
  EXPECT_EQ(e.field(), "security.certificate");
  EXPECT_THAT(e.what(), HasSubstr(files.certificate));
  EXPECT_THAT(e.what(), HasSubstr("No such file or directory"));
}

TEST_F(SecurityFilesTest, SomeFilesWithoutTheOthersNamesTheMissingOne) {
  SecurityConfig files;
  files.identity_ca = Files().identity_ca;
  const ConfigError e = ErrorOf(files);
  EXPECT_EQ(e.field(), "security.certificate");
  EXPECT_THAT(e.what(), HasSubstr("missing"));
}

TEST_F(SecurityFilesTest, DirectoryAndNonCertificateAreRefused) {
  SecurityConfig files = Files();
  files.identity_ca = Scratch().string();
  EXPECT_THAT(ErrorOf(files).what(), HasSubstr("is a directory"));
  files = Files();
  files.permissions_ca = (Scratch() / "pki" / "governance.xml").string();
  const ConfigError e = ErrorOf(files);
  EXPECT_EQ(e.field(), "security.permissions_ca");
  EXPECT_THAT(e.what(), HasSubstr("not a PEM X.509 certificate"));
}

TEST_F(SecurityFilesTest, ExpiredCertificateIsRefused) {
  const auto [cert, key] = MakeCertificate("expired", -2 * 86400, -86400);
  SecurityConfig files = Files();
  files.certificate = cert;
  files.private_key = key;
  const ConfigError e = ErrorOf(files);
  EXPECT_EQ(e.field(), "security.certificate");
  EXPECT_THAT(e.what(), HasSubstr(cert));
  EXPECT_THAT(e.what(), HasSubstr("expired"));
  EXPECT_THAT(e.what(), HasSubstr("notAfter"));
  // The same maker's valid certificate passes: the refusal is the dates.
  const auto [good_cert, good_key] = MakeCertificate("valid", -60, 86400);
  files.certificate = good_cert;
  files.private_key = good_key;
  EXPECT_NO_THROW(CheckSecurityFiles(files));
}

TEST_F(SecurityFilesTest, NotYetValidCertificateIsRefused) {
  const auto [cert, key] = MakeCertificate("future", 86400, 2 * 86400);
  SecurityConfig files = Files();
  files.certificate = cert;
  files.private_key = key;
  EXPECT_THAT(ErrorOf(files).what(), HasSubstr("not valid before"));
}

TEST_F(SecurityFilesTest, CertificateOfAnotherCaIsRefused) {
  SecurityConfig files = Files();
  files.certificate = Files("other").certificate;
  files.private_key = Files("other").private_key;
  const ConfigError e = ErrorOf(files);
  EXPECT_EQ(e.field(), "security.certificate");
  EXPECT_THAT(e.what(), HasSubstr("not signed by the identity CA '" + files.identity_ca + "'"));
}

TEST_F(SecurityFilesTest, KeyOfAnotherCertificateIsRefused) {
  SecurityConfig files = Files();
  files.private_key = Files("pki", "sub").private_key;
  const ConfigError e = ErrorOf(files);
  EXPECT_EQ(e.field(), "security.private_key");
  EXPECT_THAT(e.what(), HasSubstr(files.private_key));
  EXPECT_THAT(e.what(), HasSubstr("does not match the certificate"));
}

TEST_F(SecurityFilesTest, DocumentsNotSignedByThePermissionsCaAreRefused) {
  SecurityConfig files = Files();
  files.governance = Files("other").governance;
  ConfigError e = ErrorOf(files);
  EXPECT_EQ(e.field(), "security.governance");
  EXPECT_THAT(e.what(), HasSubstr("does not verify against the permissions CA"));
  files = Files();
  files.permissions = (Scratch() / "pki" / "participants" / "pub" / "permissions.xml").string();
  e = ErrorOf(files);
  EXPECT_EQ(e.field(), "security.permissions");
  EXPECT_THAT(e.what(), HasSubstr("not an S/MIME signed document"));
}

TEST_F(SecurityFilesTest, PermissionsOfAnotherParticipantAreRefused) {
  SecurityConfig files = Files();
  files.permissions = Files("pki", "sub").permissions;
  const ConfigError e = ErrorOf(files);
  EXPECT_EQ(e.field(), "security.permissions");
  EXPECT_THAT(e.what(), HasSubstr("no grant for the certificate's subject 'O=vtpipe,CN=pub'"));
  EXPECT_THAT(e.what(), HasSubstr("'O=vtpipe,CN=sub'"));
}

TEST_F(SecurityFilesTest, FieldNamesFollowWhereTheFilesCameFrom) {
  SecurityConfig files = Files();
  files.private_key = Files("pki", "sub").private_key;
  EXPECT_EQ(ErrorOf(files, FlagFieldName).field(), "--private-key");
  EXPECT_EQ(ErrorOf(files, StageFieldName).field(), "security_private_key");
}

TEST_F(SecurityFilesTest, ParticipantAndSubscriberRefuseBadFilesBeforeFastDds) {
  ParticipantOptions options{.domain_id = 212, .transport = Transport::kUdp};
  options.security = Files();
  options.security.governance = (Scratch() / "missing.p7s").string();
  EXPECT_THROW(Participant{options}, ConfigError);
  EXPECT_THROW(SharedParticipant(options), ConfigError);
  SubscriberOptions subscriber{.domain_id = 212, .transport = Transport::kUdp};
  subscriber.security = options.security;
  try {
    Subscriber<v1::ContactSet> s(
        "vtp/secure", [](const auto&, const auto&) {}, subscriber);
    ADD_FAILURE() << "no ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "security.governance");
    EXPECT_THAT(e.what(), HasSubstr("missing.p7s"));
  }
}

std::string ReadText(const fs::path& path) {
  std::FILE* file = std::fopen(path.c_str(), "r");
  std::string text;
  if (file == nullptr) return text;
  char buffer[4096];
  for (std::size_t n; (n = std::fread(buffer, 1, sizeof buffer, file)) > 0;) text.append(buffer, n);
  std::fclose(file);
  return text;
}

int RunInit(const std::string& arguments) {
  const std::string command = std::string(VTPIPE_BINARY) + " security init " + arguments +
                              " > /dev/null 2> " + (Scratch() / "init.err").string();
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST_F(SecurityFilesTest, InitRefusesToOverwriteGrantsTopicsAndChecksItsArguments) {
  const fs::path dir = Scratch() / "init";
  ASSERT_EQ(RunInit(dir.string() + " --participants a,b --grant 'b=vtp/b/*,vtp/c'"), 0);
  EXPECT_THAT(ReadText(dir / "participants" / "a" / "permissions.xml"),
              HasSubstr("<topic>vtp/*</topic>"));
  const std::string b = ReadText(dir / "participants" / "b" / "permissions.xml");
  EXPECT_THAT(b, HasSubstr("<topic>vtp/b/*</topic>"));
  EXPECT_THAT(b, HasSubstr("<topic>vtp/c</topic>"));
  EXPECT_THAT(b, Not(HasSubstr("<topic>vtp/*</topic>")));
  EXPECT_EQ(fs::status(dir / "participants" / "a" / "key.pem").permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write);
  const std::string ca = ReadText(dir / "identity_ca.pem");
  EXPECT_EQ(RunInit(dir.string() + " --participants a"), 2);
  EXPECT_THAT(ReadText(Scratch() / "init.err"), HasSubstr("not overwriting it without --force"));
  EXPECT_EQ(ReadText(dir / "identity_ca.pem"), ca);
  EXPECT_EQ(RunInit(dir.string() + " --participants a --force"), 0);
  EXPECT_NE(ReadText(dir / "identity_ca.pem"), ca);
  EXPECT_FALSE(fs::exists(dir / "participants" / "b"));
  EXPECT_NO_THROW(CheckSecurityFiles(SecurityConfigInDir(dir.string(), "a")));
  EXPECT_EQ(RunInit((Scratch() / "init2").string() + " --participants a --grant c=vtp/x"), 2);
  EXPECT_THAT(ReadText(Scratch() / "init.err"), HasSubstr("for a NAME of --participants"));
  EXPECT_EQ(RunInit((Scratch() / "init2").string() + " --participants a,a"), 2);
  EXPECT_THAT(ReadText(Scratch() / "init.err"), HasSubstr("listed twice"));
}

std::string GraphWithSecurity(const SecurityConfig& files) {
  std::string text =
      "name: secure\nclock: simulated\nstages:\n"
      "  sim: {kind: TactileSim, params: {rows: 4, cols: 4, rate_hz: 100}}\n"
      "  calib: {kind: TaxelCalibration}\n"
      "  features: {kind: ContactFeatures}\n"
      "connections:\n"
      "  - {from: sim.frames, to: calib.raw}\n"
      "  - {from: calib.frames, to: features.frames}\n"
      "publish:\n"
      "  - {from: features.contacts, topic: vtp/secure/contacts, domain: 213}\n"
      "security:\n";
  for (const SecurityKey& key : kSecurityKeys)
    text += "  " + std::string(key.key) + ": " + files.*key.member + "\n";
  return text;
}

TEST_F(SecurityFilesTest, GraphSectionReachesThePublishersAndReportsBadFilesAtTheirLine) {
  const SecurityConfig files = Files();
  const auto graph = Graph::FromText(GraphWithSecurity(files), "secure.yaml", BuiltinCatalog());
  const StageConfig* publisher = graph->config().FindStage("publish:vtp/secure/contacts");
  ASSERT_NE(publisher, nullptr);
  EXPECT_EQ(publisher->params["security_certificate"].as<std::string>(), files.certificate);
  EXPECT_EQ(publisher->params["security_permissions"].as<std::string>(), files.permissions);

  SecurityConfig bad = files;
  bad.private_key = Files("pki", "sub").private_key;
  try {
    Graph::FromText(GraphWithSecurity(bad), "secure.yaml", BuiltinCatalog());
    ADD_FAILURE() << "no GraphError";
  } catch (const GraphError& e) {
    ASSERT_EQ(e.diagnostics().size(), 1u) << e.what();
    EXPECT_EQ(e.diagnostics()[0].line, 15);  // the private_key line
    EXPECT_THAT(e.diagnostics()[0].message, HasSubstr("security.private_key"));
    EXPECT_THAT(e.diagnostics()[0].message, HasSubstr(bad.private_key));
  }
}

}  // namespace
}  // namespace vtp::dds
