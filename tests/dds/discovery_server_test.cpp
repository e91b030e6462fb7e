// Discovery servers (dds/discovery_server.h): parsing and its errors, the participant QoS
// of a client and of a server, the graph's `discovery:` section, the participant cache
// key, and a server and two clients on loopback exchanging a sample (control: with no
// server they do not match). Without multicast across hosts:
// discovery_server_netns_test.sh.

#include <chrono>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include <fastrtps/utils/IPLocator.h>
#include <gtest/gtest.h>
#include <unistd.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include "dds/bytes_reader.h"
#include "dds/bytes_writer.h"
#include "dds/discovery_server.h"
#include "dds/participant.h"
#include "dds/participant_cache.h"
#include "dds/qos_profile.h"
#include "pipeline/config_error.h"
#include "pipeline/graph_config.h"
#include "pipeline/graph_section.h"
#include "stages/builtin_catalog.h"

namespace vtp::dds {
namespace {

namespace frtps = eprosima::fastrtps::rtps;
using namespace std::chrono_literals;

TEST(DdsDiscoveryServer, ParsesServersWithPositionalOrExplicitIds) {
  const DiscoveryConfig config =
      ParseDiscoveryServers(" 10.0.0.1:11811 , 10.0.0.2:7400#3,10.0.0.3:1 ", "x");
  ASSERT_EQ(config.servers.size(), 3u);
  EXPECT_EQ(config.servers[0], (DiscoveryServerAddress{"10.0.0.1", 11811, 0}));
  EXPECT_EQ(config.servers[1], (DiscoveryServerAddress{"10.0.0.2", 7400, 3}));
  EXPECT_EQ(config.servers[2], (DiscoveryServerAddress{"10.0.0.3", 1, 2}));
  EXPECT_EQ(config.ToString(), "10.0.0.1:11811#0,10.0.0.2:7400#3,10.0.0.3:1#2");
  EXPECT_EQ(ParseDiscoveryServers(config.ToString(), "x"), config);
  EXPECT_FALSE(ParseDiscoveryServers("", "x").uses_server());
}

TEST(DdsDiscoveryServer, RejectsBadServersNamingFieldAndValue) {
  for (const char* bad :
       {"10.0.0.1", "10.0.0.1:", "10.0.0.1:0", "10.0.0.1:70000", "host:11811", "10.0.0:11811",
        "10.0.0.1:11811#256", "10.0.0.1:11811#x", "10.0.0.1:118 11"}) {
    try {
      ParseDiscoveryServers(std::string("10.0.0.9:11811,") + bad, "--discovery-server");
      ADD_FAILURE() << bad << " accepted";
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.field(), "--discovery-server");
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(ParseDiscoveryServers("10.0.0.1:11811,,10.0.0.2:11811", "x"), ConfigError);
}

TEST(DdsDiscoveryServer, GuidPrefixFollowsFastDdsConvention) {
  EXPECT_EQ(DiscoveryServerGuidPrefix(0), "44.53.00.5f.45.50.52.4f.53.49.4d.41");
  EXPECT_EQ(DiscoveryServerGuidPrefix(10), "44.53.0a.5f.45.50.52.4f.53.49.4d.41");
}

TEST(DdsDiscoveryServer, ClientQosNamesEachServerAndDropsMulticast) {
  ParticipantOptions options;
  options.domain_id = 5;
  options.transport = Transport::kBoth;
  options.initial_peers = {"10.9.9.9"};
  options.discovery = ParseDiscoveryServers("10.1.2.3:11811,10.1.2.4:7000#7", "x");
  const auto qos = MakeParticipantQos(options);
  const auto& builtin = qos.wire_protocol().builtin;
  EXPECT_EQ(builtin.discovery_config.discoveryProtocol, frtps::DiscoveryProtocol_t::CLIENT);
  ASSERT_EQ(builtin.discovery_config.m_DiscoveryServers.size(), 2u);
  const auto& second = builtin.discovery_config.m_DiscoveryServers.back();
  std::ostringstream prefix;
  prefix << second.guidPrefix;
  EXPECT_EQ(prefix.str(), "44.53.07.5f.45.50.52.4f.53.49.4d.41");
  ASSERT_EQ(second.metatrafficUnicastLocatorList.size(), 1u);
  const frtps::Locator_t& locator = *second.metatrafficUnicastLocatorList.begin();
  EXPECT_EQ(frtps::IPLocator::ip_to_string(locator), "10.1.2.4");
  EXPECT_EQ(locator.port, 7000u);
  EXPECT_TRUE(builtin.metatrafficMulticastLocatorList.empty());
  EXPECT_TRUE(builtin.initialPeersList.empty());

  options.discovery.super_client = true;
  EXPECT_EQ(MakeParticipantQos(options).wire_protocol().builtin.discovery_config.discoveryProtocol,
            frtps::DiscoveryProtocol_t::SUPER_CLIENT);
  options.discovery = {};
  EXPECT_EQ(MakeParticipantQos(options).wire_protocol().builtin.discovery_config.discoveryProtocol,
            frtps::DiscoveryProtocol_t::SIMPLE);
}

TEST(DdsDiscoveryServer, SharedMemoryOnlyClientIsAConfigError) {
  ParticipantOptions options;
  options.transport = Transport::kShm;
  options.discovery = ParseDiscoveryServers("10.1.2.3:11811", "x");
  try {
    MakeParticipantQos(options);
    ADD_FAILURE() << "shm client accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.field(), "discovery.server");
    EXPECT_NE(std::string(e.what()).find("10.1.2.3:11811"), std::string::npos) << e.what();
  }
}

TEST(DdsDiscoveryServer, ServerQosListensOnItsAddressWithItsPrefix) {
  const auto qos = MakeDiscoveryServerQos({"127.0.0.1", 14520, 2});
  const auto& builtin = qos.wire_protocol().builtin;
  EXPECT_EQ(builtin.discovery_config.discoveryProtocol, frtps::DiscoveryProtocol_t::SERVER);
  std::ostringstream prefix;
  prefix << qos.wire_protocol().prefix;
  EXPECT_EQ(prefix.str(), "44.53.02.5f.45.50.52.4f.53.49.4d.41");
  ASSERT_EQ(builtin.metatrafficUnicastLocatorList.size(), 1u);
  EXPECT_EQ(builtin.metatrafficUnicastLocatorList.begin()->port, 14520u);
}

GraphConfig ParseWithSections(const std::string& text, std::vector<Diagnostic>& diagnostics) {
  return ParseGraphConfig(text, "g.yaml", diagnostics, &BuiltinCatalog().sections());
}

constexpr const char* kGraph = R"(name: g
stages:
  sim: {kind: TactileSim}
  contacts: {kind: ContactFeatures}
  cmd_in: {kind: DdsSubscribe, params: {topic: a/cmd, type: Twist}}
  own: {kind: DdsSubscribe, params: {topic: a/own, type: Twist, discovery_server: "10.0.0.7:9"}}
connections:
  - {from: sim.frames, to: contacts.frames}
publish:
  - {from: contacts.contacts, topic: a/contacts}
)";

TEST(DdsDiscoveryServer, SectionSetsEveryDdsStageThatSetsNoneItself) {
  std::vector<Diagnostic> diagnostics;
  const GraphConfig config = ParseWithSections(
      std::string(kGraph) + "discovery: {server: [\"10.0.0.1:11811\", \"10.0.0.2:11811\"]}\n",
      diagnostics);
  ASSERT_TRUE(diagnostics.empty()) << diagnostics.front().message;
  const auto param = [&](const char* stage) {
    const StageConfig* s = config.FindStage(stage);
    return s && s->params["discovery_server"] ? s->params["discovery_server"].as<std::string>()
                                              : std::string("(none)");
  };
  EXPECT_EQ(param("cmd_in"), "10.0.0.1:11811#0,10.0.0.2:11811#1");
  EXPECT_EQ(param("publish:a/contacts"), "10.0.0.1:11811#0,10.0.0.2:11811#1");
  EXPECT_EQ(param("own"), "10.0.0.7:9");
  EXPECT_EQ(param("contacts"), "(none)");

  const GraphConfig plain = ParseWithSections(kGraph, diagnostics);
  ASSERT_TRUE(diagnostics.empty());
  EXPECT_FALSE(plain.FindStage("cmd_in")->params["discovery_server"]);
}

TEST(DdsDiscoveryServer, SectionReportsABadServerWhereItIsWritten) {
  for (const char* bad : {"{server: \"10.0.0.1:99999\"}", "{server: [\"10.0.0.1\"]}",
                          "{servers: \"10.0.0.1:11811\"}", "\"10.0.0.1:11811\""}) {
    std::vector<Diagnostic> diagnostics;
    ParseWithSections(std::string(kGraph) + "discovery: " + bad + "\n", diagnostics);
    ASSERT_EQ(diagnostics.size(), 1u) << bad;
    EXPECT_EQ(diagnostics[0].line, 11) << bad;
    EXPECT_NE(diagnostics[0].message.find("discovery"), std::string::npos)
        << diagnostics[0].message;
  }
  std::vector<Diagnostic> diagnostics;
  ParseWithSections(std::string(kGraph) + "discovery: {server: \"10.0.0.1:99999\"}\n", diagnostics);
  ASSERT_EQ(diagnostics.size(), 1u);
  EXPECT_NE(diagnostics[0].message.find("discovery.server = '10.0.0.1:99999'"), std::string::npos)
      << diagnostics[0].message;
}

int TestDomain() { return 1 + static_cast<int>(::getpid() % 200); }

TEST(DdsDiscoveryServer, CacheKeepsClientsAndMulticastParticipantsApart) {
  ParticipantOptions plain{.domain_id = TestDomain(), .transport = Transport::kUdp};
  ParticipantOptions client = plain;
  client.discovery = ParseDiscoveryServers("127.0.0.1:1", "x");
  const auto a = SharedParticipant(plain);
  const auto b = SharedParticipant(client);
  const auto c = SharedParticipant(client);
  EXPECT_NE(a.get(), b.get());
  EXPECT_EQ(b.get(), c.get());
}

/// Whether a reader and a writer, clients of `servers` on loopback, exchange a sample.
bool ClientsExchange(const std::string& servers, const std::string& topic) {
  ParticipantOptions options{.domain_id = TestDomain(), .transport = Transport::kUdp};
  options.discovery = ParseDiscoveryServers(servers, "x");
  options.name = "writer_client";
  Participant writer_side(options);
  options.name = "reader_client";
  Participant reader_side(options);
  std::atomic<int> received{0};
  BytesReader reader(reader_side, topic, "vtp::DiscoveryTestBytes", QosProfileByName("state", 4),
                     [&](std::span<const std::uint8_t> bytes, const SampleMeta&) {
                       if (bytes.size() == 3 && bytes[2] == 42) received.fetch_add(1);
                     });
  BytesWriter writer(writer_side, topic, "vtp::DiscoveryTestBytes", QosProfileByName("state", 4));
  if (!writer.WaitForReaders(1, 4s)) return false;
  writer.Write(std::vector<std::uint8_t>{1, 2, 42});
  for (int i = 0; i < 400 && received.load() == 0; ++i) std::this_thread::sleep_for(10ms);
  return received.load() == 1;
}

TEST(DdsDiscoveryServer, ClientsMatchThroughAServerAndNotWithoutIt) {
  SetIntraprocessDelivery(false);  // the sample crosses UDP, as between hosts
  const std::uint16_t port = static_cast<std::uint16_t>(20000 + ::getpid() % 20000);
  const std::string server = "127.0.0.1:" + std::to_string(port);
  // Control: nobody listens at the address, so the clients never learn of each other.
  EXPECT_FALSE(ClientsExchange(server, "vtp_test/ds/none"));
  auto* factory = eprosima::fastdds::dds::DomainParticipantFactory::get_instance();
  auto* participant =
      factory->create_participant(static_cast<eprosima::fastdds::dds::DomainId_t>(TestDomain()),
                                  MakeDiscoveryServerQos({"127.0.0.1", port, 0}));
  ASSERT_NE(participant, nullptr);
  EXPECT_TRUE(ClientsExchange(server, "vtp_test/ds/through"));
  factory->delete_participant(participant);
  SetIntraprocessDelivery(true);
}

}  // namespace
}  // namespace vtp::dds
