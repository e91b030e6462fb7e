// `vtpipe security init`: a development PKI for DDS Security (security_command.h).
#include "apps/vtpipe/security_command.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "apps/vtpipe/commands.h"
#include "apps/vtpipe/pki_documents.h"
#include "dds/security.h"

extern char** environ;

namespace vtp::cli {
namespace {

namespace fs = std::filesystem;

struct InitArgs {
  std::string dir;
  std::vector<std::string> participants;
  std::vector<std::string> topics = {"vtp/*", "rt/vtp/*"};
  std::vector<std::string> grants;  ///< "NAME=t1,t2": NAME's topics instead of --topics
  int days = 365;
  bool force = false;
};

/// A usage problem: printed, exit 2.
struct InitError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

bool ValidName(const std::string& name) {
  return !name.empty() && name.size() <= 64 && name != "." && name != ".." &&
         std::all_of(name.begin(), name.end(), [](char c) {
           return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
         });
}

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> items;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) items.push_back(item);
  }
  return items;
}

void WriteFile(const fs::path& path, const std::string& text, fs::perms perms) {
  std::ofstream out(path, std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path.string());
  fs::permissions(path, perms);
}

/// Runs `openssl args...` with its output in `log`; throws with the log's tail on failure.
void Openssl(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<std::string> argv_text = {"openssl"};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, "openssl", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) {
    throw InitError("cannot run the `openssl` command (" + std::string(std::strerror(spawned)) +
                    "); install it: apt-get install openssl (scripts/setup lists it)");
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return;
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  std::string command;
  for (const std::string& a : argv_text) command += (command.empty() ? "" : " ") + a;
  throw std::runtime_error("`" + command + "` failed:\n" + text.str());
}

class PkiMaker {
 public:
  explicit PkiMaker(const InitArgs& args) : args_(args), root_(fs::absolute(args.dir)) {}

  void Make() {
    fs::create_directories(root_);
    fs::create_directories(root_ / "private");
    fs::permissions(root_ / "private", fs::perms::owner_all);
    log_ = root_ / "private" / "openssl.log";
    WriteFile(root_ / "private" / "openssl.cnf", OpensslConfig(), kPublic);
    MakeCa("identity_ca", "vtpipe identity CA");
    MakeCa("permissions_ca", "vtpipe permissions CA");
    WriteFile(root_ / "governance.xml", GovernanceXml(), kPublic);
    Sign(root_ / "governance.xml", root_ / "governance.p7s");
    const std::time_t now = std::time(nullptr);
    const std::time_t until = now + static_cast<std::time_t>(args_.days) * 86400;
    int serial = 1;
    for (const std::string& name : args_.participants) {
      const fs::path own = root_ / "participants" / name;
      fs::create_directories(own);
      const fs::path key = own / "key.pem";
      Openssl({"genpkey", "-algorithm", "EC", "-pkeyopt", "ec_paramgen_curve:P-256", "-out",
               key.string()},
              log_);
      fs::permissions(key, kSecret);
      const fs::path csr = root_ / "private" / (name + ".csr");
      Openssl({"req", "-new", "-config", Config(), "-key", key.string(), "-subj",
               "/CN=" + name + "/O=vtpipe", "-out", csr.string()},
              log_);
      Openssl({"x509", "-req", "-in", csr.string(), "-CA", (root_ / "identity_ca.pem").string(),
               "-CAkey", (root_ / "private" / "identity_ca_key.pem").string(), "-set_serial",
               std::to_string(++serial), "-days", std::to_string(args_.days), "-sha256", "-extfile",
               Config(), "-extensions", "v3_participant", "-out", (own / "cert.pem").string()},
              log_);
      fs::remove(csr);
      WriteFile(own / "permissions.xml",
                PermissionsXml(name, SubjectOf(name), now - 60, until, TopicsOf(name)), kPublic);
      Sign(own / "permissions.xml", own / "permissions.p7s");
    }
    fs::remove(log_);
  }

 private:
  static constexpr fs::perms kPublic = fs::perms::owner_read | fs::perms::owner_write |
                                       fs::perms::group_read | fs::perms::others_read;
  static constexpr fs::perms kSecret = fs::perms::owner_read | fs::perms::owner_write;

  /// The subject of `name`'s certificate as Fast DDS 2.9 compares it with a grant's
  /// subject_name: RFC 2253, whose order is the reverse of -subj's.
  static std::string SubjectOf(const std::string& name) { return "O=vtpipe,CN=" + name; }

  std::string Config() const { return (root_ / "private" / "openssl.cnf").string(); }

  void MakeCa(const std::string& file, const std::string& common_name) {
    const fs::path key = root_ / "private" / (file + "_key.pem");
    Openssl({"genpkey", "-algorithm", "EC", "-pkeyopt", "ec_paramgen_curve:P-256", "-out",
             key.string()},
            log_);
    fs::permissions(key, kSecret);
    Openssl({"req", "-x509", "-new", "-config", Config(), "-extensions", "v3_ca", "-key",
             key.string(), "-sha256", "-days", std::to_string(args_.days), "-subj",
             "/CN=" + common_name + "/O=vtpipe", "-out", (root_ / (file + ".pem")).string()},
            log_);
  }

  void Sign(const fs::path& xml, const fs::path& signed_file) {
    Openssl({"smime", "-sign", "-text", "-in", xml.string(), "-out", signed_file.string(),
             "-signer", (root_ / "permissions_ca.pem").string(), "-inkey",
             (root_ / "private" / "permissions_ca_key.pem").string()},
            log_);
    fs::permissions(signed_file, kPublic);
  }

  std::vector<std::string> TopicsOf(const std::string& name) const {
    for (const std::string& grant : args_.grants) {
      const std::size_t eq = grant.find('=');
      if (grant.substr(0, eq) == name) return SplitList(grant.substr(eq + 1));
    }
    return args_.topics;
  }

  const InitArgs& args_;
  fs::path root_;
  fs::path log_;
};

void CheckArgs(const InitArgs& args) {
  if (args.participants.empty()) throw InitError("--participants needs at least one name");
  std::map<std::string, int> seen;
  for (const std::string& name : args.participants) {
    if (!ValidName(name)) {
      throw InitError("participant name '" + name +
                      "' must be 1..64 of letters, digits, '_', '-', '.'");
    }
    if (++seen[name] > 1) throw InitError("participant '" + name + "' is listed twice");
  }
  if (args.topics.empty()) throw InitError("--topics needs at least one topic expression");
  for (const std::string& grant : args.grants) {
    const std::size_t eq = grant.find('=');
    if (eq == std::string::npos || seen.count(grant.substr(0, eq)) == 0 ||
        SplitList(grant.substr(eq + 1)).empty()) {
      throw InitError("--grant '" + grant +
                      "' must be NAME=topic[,topic...] for a NAME of --participants");
    }
  }
  if (args.days < 1) throw InitError("--days must be at least 1");
  const fs::path root(args.dir);
  for (const char* mine :
       {"identity_ca.pem", "permissions_ca.pem", "governance.p7s", "participants", "private"}) {
    if (fs::exists(root / mine) && !args.force) {
      throw InitError(args.dir + " already holds a PKI (" + mine +
                      "); not overwriting it without --force");
    }
  }
}

void PrintSections(const InitArgs& args) {
  const std::string root = fs::absolute(args.dir).lexically_normal().string();
  std::cout << "# DDS Security PKI in " << root << " (docs/security.md).\n"
            << "# " << root << "/private holds the CA keys: keep it off the robots.\n";
  for (const std::string& name : args.participants) {
    const dds::SecurityConfig files = dds::SecurityConfigInDir(root, name);
    std::cout << "\n# participant " << name << ": paste into its graph file\nsecurity:\n";
    for (const dds::SecurityKey& key : dds::kSecurityKeys) {
      std::cout << "  " << key.key << ": " << files.*key.member << "\n";
    }
  }
}

int Init(const InitArgs& args) {
  const auto start = std::chrono::steady_clock::now();
  try {
    CheckArgs(args);
    if (args.force) {
      fs::remove_all(fs::path(args.dir) / "participants");
      fs::remove_all(fs::path(args.dir) / "private");
    }
    PkiMaker(args).Make();
  } catch (const InitError& e) {
    std::cerr << "vtpipe security init: " << e.what() << "\n";
    return kExitBadConfig;
  } catch (const std::exception& e) {
    std::cerr << "vtpipe security init: " << e.what() << "\n";
    return kExitStageFailed;
  }
  PrintSections(args);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(stderr, "vtpipe security init: %zu participant%s in %.2f s\n",
               args.participants.size(), args.participants.size() == 1 ? "" : "s", seconds);
  return kExitOk;
}

}  // namespace

void RegisterSecurityCommand(CLI::App& app, CommandList& commands) {
  CLI::App* security = app.add_subcommand("security", "DDS Security tools (docs/security.md)");
  security->require_subcommand(1);
  auto args = std::make_shared<InitArgs>();
  CLI::App* init = security->add_subcommand(
      "init",
      "make a development PKI with openssl: identity and permissions CAs (ECDSA P-256), a\n"
      "certificate and key per participant, governance (every topic access-controlled and\n"
      "encrypted, discovery protected) and per-participant permissions allowing --topics,\n"
      "S/MIME-signed; prints each participant's `security:` section. Refuses to overwrite.");
  init->add_option("dir", args->dir, "folder to make the PKI in")->required();
  init->add_option("--participants", args->participants, "participant names, e.g. robot,station")
      ->delimiter(',')
      ->required();
  init->add_option("--topics", args->topics,
                   "topic expressions (fnmatch: * matches any text, / too) every participant "
                   "may publish and subscribe")
      ->delimiter(',')
      ->capture_default_str();
  init->add_option("--grant", args->grants,
                   "NAME=t1,t2: participant NAME gets these topics instead of --topics "
                   "(repeatable)");
  init->add_option("--days", args->days, "validity of certificates and permissions, days")
      ->capture_default_str();
  init->add_flag("--force", args->force, "replace a PKI already in DIR");
  commands.emplace_back(init, [args] { return Init(*args); });
}

}  // namespace vtp::cli
