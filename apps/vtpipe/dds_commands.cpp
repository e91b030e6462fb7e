// `vtpipe echo TOPIC [--json] [--count N] [--type T]` and `vtpipe topics`.
#include "apps/vtpipe/dds_commands.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <string_view>
#include <thread>

#include <google/protobuf/message.h>
#include <google/protobuf/util/json_util.h>

#include "apps/vtpipe/commands.h"
#include "dds/bytes_reader.h"
#include "dds/participant.h"
#include "dds/participant_cache.h"
#include "dds/qos_profile.h"
#include "dds/security.h"
#include "dds/topic_discovery.h"
#include "pipeline/config_error.h"
#include "wire/wire_type.h"

namespace vtp::cli {
namespace {

volatile std::sig_atomic_t g_echo_stop = 0;
constexpr long long kInvalidReasonsShown = 10;  // then invalid samples are only counted
extern "C" void OnEchoStop(int) { g_echo_stop = 1; }

struct DdsArgs {
  int domain_id = -1;
  std::string transport = "both";
  double wait_s = 10.0;
  dds::SecurityConfig security;
  std::string pki_dir;      ///< --pki: a `vtpipe security init` folder
  std::string participant;  ///< --participant: whose files of it
  std::string discovery_server;
};

struct EchoArgs {
  std::string topic;
  bool json = false;
  long long count = 0;
  std::string type;
  std::string qos = "sensor";
  int depth = 64;
};

void AddDdsOptions(CLI::App* cmd, DdsArgs& args, const char* wait_help) {
  cmd->add_option("--domain", args.domain_id, "DDS domain id; default $VTP_DDS_DOMAIN, else 0");
  cmd->add_option("--transport", args.transport, "shm, udp or both")->capture_default_str();
  cmd->add_option("--discovery-server", args.discovery_server,
                  "discover through Fast DDS discovery servers ADDR:PORT[#ID],... instead of "
                  "multicast (docs/multi_host.md)");
  cmd->add_option("--wait", args.wait_s, wait_help)
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  for (const dds::SecurityKey& key : dds::kSecurityKeys) {
    cmd->add_option(std::string(key.flag), args.security.*key.member, std::string(key.doc))
        ->group("DDS Security (docs/security.md)");
  }
  cmd->add_option("--pki", args.pki_dir,
                  "DDS Security: a `vtpipe security init` folder; the files of --participant "
                  "in it fill the flags not given")
      ->group("DDS Security (docs/security.md)");
  cmd->add_option("--participant", args.participant, "DDS Security: the participant of --pki")
      ->group("DDS Security (docs/security.md)");
}

/// The security files of the flags (and --pki), checked, errors naming the flag.
dds::SecurityConfig SecurityOf(const DdsArgs& args) {
  dds::SecurityConfig security = args.security;
  Require(args.pki_dir.empty() == args.participant.empty(), "--pki", "'" + args.pki_dir + "'",
          "--pki and --participant go together");
  if (!args.pki_dir.empty()) {
    const dds::SecurityConfig in_dir = dds::SecurityConfigInDir(args.pki_dir, args.participant);
    for (const dds::SecurityKey& key : dds::kSecurityKeys) {
      if ((security.*key.member).empty()) security.*key.member = in_dir.*key.member;
    }
  }
  dds::CheckSecurityFiles(security, dds::FlagFieldName);
  return security;
}

dds::ParticipantOptions ToOptions(const DdsArgs& args, const char* name) {
  dds::ParticipantOptions options;
  options.domain_id = args.domain_id;
  options.transport = dds::ParseTransport(args.transport);
  options.name = name;
  options.security = SecurityOf(args);
  options.discovery = dds::ParseDiscoveryServers(args.discovery_server, "--discovery-server");
  options.discovery.super_client = true;  // sees every topic, as multicast discovery would
  return options;
}

std::chrono::milliseconds Millis(double s) {
  return std::chrono::milliseconds(static_cast<long long>(s * 1000));
}

/// The wire type `name` names (in-process "ContactSet", protobuf "vtp.v1.ContactSet" or
/// DDS "vtp::ContactSet"), or nullptr.
const io::WireType* WireTypeNamed(const std::string& name) {
  if (const io::WireType* t = io::FindWireType(name)) return t;
  return io::FindWireTypeByWireName(name);
}

int Echo(const EchoArgs& args, const DdsArgs& dds_args) {
  try {
    const dds::ParticipantOptions options = ToOptions(dds_args, "vtpipe_echo");
    std::string type_name = args.type;
    if (type_name.empty()) {
      dds::TopicDiscovery discovery(options);
      type_name = discovery.WaitForWriterType(args.topic, Millis(dds_args.wait_s));
      if (type_name.empty()) {
        std::cerr << "vtpipe echo: no writer of topic '" << args.topic << "' found on domain "
                  << discovery.domain_id() << " within " << dds_args.wait_s
                  << " s; give --type or check the domain (--domain, $" << dds::kDomainEnvVar
                  << ") and transport\n";
        return kExitStageFailed;
      }
    }
    const io::WireType* wire = WireTypeNamed(type_name);
    if (wire == nullptr) {
      std::cerr << "vtpipe echo: topic '" << args.topic << "' has type '" << type_name
                << "', which is not a vtpipe wire type; known: " << io::WireTypeNames() << "\n";
      return kExitBadConfig;
    }
    const google::protobuf::Message* prototype =
        google::protobuf::MessageFactory::generated_factory()->GetPrototype(&wire->descriptor());
    std::unique_ptr<google::protobuf::Message> message(prototype->New());
    google::protobuf::util::JsonPrintOptions json_options;
    json_options.preserve_proto_field_names = true;

    std::mutex mutex;
    std::condition_variable done;
    long long printed = 0;
    long long unparsable = 0;
    long long invalid = 0;
    std::string text;
    std::string why;
    auto on_sample = [&](std::span<const std::uint8_t> bytes, const dds::SampleMeta&) {
      std::lock_guard lock(mutex);
      if (args.count > 0 && printed >= args.count) return;
      // DdsSubscribe's checks (the type's parse and FromProto: counts, finiteness, ...).
      const std::string_view view(reinterpret_cast<const char*>(bytes.data()), bytes.size());
      if (!wire->Validate(view, &why)) {
        if (++invalid <= kInvalidReasonsShown) {
          std::cerr << "vtpipe echo: skipped an invalid " << wire->dds_type_name() << ": " << why
                    << (invalid == kInvalidReasonsShown ? " (further ones only counted)" : "")
                    << "\n";
        }
        return;
      }
      message->Clear();
      if (!message->ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
        ++unparsable;
        return;
      }
      if (args.json) {
        text.clear();
        if (!google::protobuf::util::MessageToJsonString(*message, &text, json_options).ok()) {
          ++unparsable;
          return;
        }
      } else {
        text = message->ShortDebugString();
      }
      std::fwrite(text.data(), 1, text.size(), stdout);
      std::fputc('\n', stdout);
      std::fflush(stdout);
      ++printed;
      if (args.count > 0 && printed >= args.count) done.notify_all();
    };

    std::shared_ptr<dds::Participant> participant = dds::SharedParticipant(options);
    dds::BytesReader reader(*participant, args.topic, wire->dds_type_name(),
                            dds::QosProfileByName(args.qos, args.depth), on_sample);
    std::signal(SIGINT, OnEchoStop);
    std::signal(SIGTERM, OnEchoStop);
    {
      std::unique_lock lock(mutex);
      while (g_echo_stop == 0 && !(args.count > 0 && printed >= args.count))
        done.wait_for(lock, std::chrono::milliseconds(100));
    }
    std::lock_guard lock(mutex);
    const std::uint64_t bad = reader.undecodable() + static_cast<std::uint64_t>(unparsable);
    std::cerr << "vtpipe echo: " << printed << " sample" << (printed == 1 ? "" : "s") << " of "
              << wire->dds_type_name() << " on '" << args.topic << "'";
    if (bad > 0) std::cerr << ", " << bad << " undecodable skipped";
    if (invalid > 0) std::cerr << ", " << invalid << " invalid skipped";
    std::cerr << "\n";
    return kExitOk;
  } catch (const ConfigError& e) {
    std::cerr << "vtpipe echo: " << e.what() << "\n";
    return kExitBadConfig;
  } catch (const std::exception& e) {
    std::cerr << "vtpipe echo: " << e.what() << "\n";
    return kExitStageFailed;
  }
}

int Topics(const DdsArgs& dds_args) {
  try {
    dds::TopicDiscovery discovery(ToOptions(dds_args, "vtpipe_topics"));
    std::this_thread::sleep_for(Millis(dds_args.wait_s));
    const std::vector<dds::DiscoveredTopic> topics = discovery.Topics();
    std::size_t width = 5;
    for (const auto& t : topics) width = std::max(width, t.topic.size());
    std::printf("%-*s  %-40s %7s %7s\n", static_cast<int>(width), "TOPIC", "TYPE", "WRITERS",
                "READERS");
    for (const auto& t : topics) {
      std::printf("%-*s  %-40s %7d %7d\n", static_cast<int>(width), t.topic.c_str(), t.type.c_str(),
                  t.writers, t.readers);
    }
    std::fprintf(stderr, "vtpipe topics: %zu topic%s on domain %d after %.1f s\n", topics.size(),
                 topics.size() == 1 ? "" : "s", discovery.domain_id(), dds_args.wait_s);
    return kExitOk;
  } catch (const ConfigError& e) {
    std::cerr << "vtpipe topics: " << e.what() << "\n";
    return kExitBadConfig;
  } catch (const std::exception& e) {
    std::cerr << "vtpipe topics: " << e.what() << "\n";
    return kExitStageFailed;
  }
}

}  // namespace

void RegisterDdsCommands(CLI::App& app, CommandList& commands) {
  auto echo_args = std::make_shared<EchoArgs>();
  auto echo_dds = std::make_shared<DdsArgs>();
  CLI::App* echo = app.add_subcommand(
      "echo",
      "print the samples of a DDS topic, one a line (protobuf text, or JSON with --json);\n"
      "the type comes from discovery unless --type names it. Samples that fail the type's\n"
      "checks (DdsSubscribe's) are skipped and counted. Ctrl-C or --count stops.");
  echo->add_option("topic", echo_args->topic, "DDS topic, e.g. vtp/left/contacts")->required();
  echo->add_flag("--json", echo_args->json, "print protobuf JSON");
  echo->add_option("--count", echo_args->count, "exit after N samples")
      ->check(CLI::NonNegativeNumber);
  echo->add_option("--type", echo_args->type,
                   "type: ContactSet, vtp.v1.ContactSet or vtp::ContactSet");
  echo->add_option("--qos", echo_args->qos,
                   "reader QoS: sensor gets live samples from any writer; state also a "
                   "transient-local writer's history")
      ->capture_default_str();
  echo->add_option("--depth", echo_args->depth, "reader history depth")->capture_default_str();
  AddDdsOptions(echo, *echo_dds, "seconds to wait for a writer when the type is discovered");
  commands.emplace_back(echo, [echo_args, echo_dds] { return Echo(*echo_args, *echo_dds); });

  auto topics_dds = std::make_shared<DdsArgs>();
  topics_dds->wait_s = 4.0;  // covers one periodic announcement (3 s) if a first one is missed
  CLI::App* topics =
      app.add_subcommand("topics", "list the DDS topics, types, writers and readers discovered");
  AddDdsOptions(topics, *topics_dds, "seconds to listen to discovery");
  commands.emplace_back(topics, [topics_dds] { return Topics(*topics_dds); });
}

}  // namespace vtp::cli
