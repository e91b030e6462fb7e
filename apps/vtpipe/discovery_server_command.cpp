// `vtpipe discovery-server`: a Fast DDS discovery server in-process.
#include "apps/vtpipe/discovery_server_command.h"

#include <chrono>
#include <csignal>
#include <iostream>
#include <memory>
#include <string>
#include <thread>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include "apps/vtpipe/commands.h"
#include "dds/discovery_server.h"
#include "dds/participant.h"
#include "pipeline/config_error.h"

namespace vtp::cli {
namespace {

namespace fdds = eprosima::fastdds::dds;
namespace frtps = eprosima::fastrtps::rtps;

volatile std::sig_atomic_t g_server_stop = 0;
extern "C" void OnServerStop(int) { g_server_stop = 1; }

struct ServerArgs {
  std::string listen;
  int id = 0;
  int domain_id = -1;
  bool backup = false;
};

/// Prints each client that comes and goes (to stderr, one line each).
class ClientLog final : public fdds::DomainParticipantListener {
 public:
  void on_participant_discovery(fdds::DomainParticipant*,
                                frtps::ParticipantDiscoveryInfo&& info) override {
    using Status = frtps::ParticipantDiscoveryInfo::DISCOVERY_STATUS;
    const char* what = nullptr;
    switch (info.status) {
      case Status::DISCOVERED_PARTICIPANT:
        what = "client joined";
        break;
      case Status::REMOVED_PARTICIPANT:
        what = "client left";
        break;
      case Status::DROPPED_PARTICIPANT:
        what = "client lost (lease expired)";
        break;
      default:
        return;
    }
    std::cerr << "vtpipe discovery-server: " << what << ": " << info.info.m_participantName << " ("
              << info.info.m_guid.guidPrefix << ")" << std::endl;
  }
};

int Serve(const ServerArgs& args) {
  try {
    const dds::DiscoveryServerAddress listen =
        dds::ParseDiscoveryServer(args.listen, "--listen", args.id);
    Require(args.listen.find('#') == std::string::npos || args.id == 0 || args.id == listen.id,
            "--id", args.id, "differs from the #ID of --listen");
    const int domain = dds::ResolveDomainId(args.domain_id);
    ClientLog log;
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    fdds::DomainParticipant* participant = factory->create_participant(
        static_cast<fdds::DomainId_t>(domain), dds::MakeDiscoveryServerQos(listen, args.backup),
        &log, fdds::StatusMask::none());
    if (participant == nullptr) {
      std::cerr << "vtpipe discovery-server: Fast DDS cannot start a server on udp "
                << listen.address << ":" << listen.port << " (address not on this host, or "
                << "the port in use?)\n";
      return kExitStageFailed;
    }
    std::signal(SIGINT, OnServerStop);
    std::signal(SIGTERM, OnServerStop);
    std::cerr << "vtpipe discovery-server: listening on udp " << listen.address << ":"
              << listen.port << ", server id " << listen.id << " (GUID prefix "
              << dds::DiscoveryServerGuidPrefix(listen.id) << "), domain " << domain
              << (args.backup ? ", backup" : "") << "; clients: --discovery-server "
              << listen.address << ":" << listen.port
              << (listen.id != 0 ? "#" + std::to_string(listen.id) : "") << std::endl;
    while (g_server_stop == 0) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    participant->set_listener(nullptr);
    factory->delete_participant(participant);
    std::cerr << "vtpipe discovery-server: stopped\n";
    return kExitOk;
  } catch (const ConfigError& e) {
    std::cerr << "vtpipe discovery-server: " << e.what() << "\n";
    return kExitBadConfig;
  } catch (const std::exception& e) {
    std::cerr << "vtpipe discovery-server: " << e.what() << "\n";
    return kExitStageFailed;
  }
}

}  // namespace

void RegisterDiscoveryServerCommand(CLI::App& app, CommandList& commands) {
  auto args = std::make_shared<ServerArgs>();
  CLI::App* cmd = app.add_subcommand(
      "discovery-server",
      "run a Fast DDS discovery server (until Ctrl-C) for graphs with discovery: {server: ...}\n"
      "and tools with --discovery-server, where multicast does not reach (docs/multi_host.md).\n"
      "Its GUID prefix is 44.53.<id>.5f.45.50.52.4f.53.49.4d.41, as fast-discovery-server -i id.");
  cmd->add_option("--listen", args->listen,
                  "ADDR:PORT to listen on for clients over UDP (0.0.0.0: every interface; "
                  "Fast DDS's usual port is 11811)")
      ->required();
  cmd->add_option("--id", args->id, "server id 0..255 (selects the GUID prefix)")
      ->check(CLI::Range(0, dds::kMaxDiscoveryServerId))
      ->capture_default_str();
  cmd->add_option("--domain", args->domain_id, "DDS domain id; default $VTP_DDS_DOMAIN, else 0");
  cmd->add_flag("--backup", args->backup,
                "a BACKUP server: keeps what it learns in server-<prefix>.db/.json in the working "
                "folder and reloads it when restarted after a crash");
  commands.emplace_back(cmd, [args] { return Serve(*args); });
}

}  // namespace vtp::cli
