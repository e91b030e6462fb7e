// VTP_DDS_PEERS / ParticipantOptions::initial_peers: parsing, errors, and the locators
// they put into the participant QoS. (Discovery through them across a router is
// netns_test.sh's second run.)

#include <cstdlib>
#include <string>
#include <vector>

#include <fastrtps/utils/IPLocator.h>
#include <gtest/gtest.h>

#include "dds/initial_peers.h"
#include "dds/participant.h"
#include "pipeline/config_error.h"

namespace vtp::dds {
namespace {

TEST(DdsInitialPeers, ParsesAddressesWithOptionalPorts) {
  EXPECT_EQ(ParseInitialPeers(" 10.0.0.2, ,10.0.0.3:7412 ", "x"),
            (std::vector<std::string>{"10.0.0.2", "10.0.0.3:7412"}));
  EXPECT_TRUE(ParseInitialPeers("", "x").empty());
}

TEST(DdsInitialPeers, RejectsBadItemsNamingThem) {
  for (const char* bad :
       {"host.local", "10.0.0", "10.0.0.2:", "10.0.0.2:0", "10.0.0.2:70000", "10.0.0.2:12x"}) {
    try {
      ParseInitialPeers(std::string("10.0.0.1,") + bad, kPeersEnvVar);
      ADD_FAILURE() << bad << " accepted";
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.field(), kPeersEnvVar);
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  }
}

TEST(DdsInitialPeers, OptionWinsOverEnvironmentAndBothReachTheQos) {
  ::setenv(kPeersEnvVar, "10.1.2.3", 1);
  ParticipantOptions options;
  options.transport = Transport::kUdp;
  auto qos = MakeParticipantQos(options);
  ASSERT_EQ(qos.wire_protocol().builtin.initialPeersList.size(), 1u);
  const auto& locator = *qos.wire_protocol().builtin.initialPeersList.begin();
  EXPECT_EQ(locator.kind, LOCATOR_KIND_UDPv4);
  EXPECT_EQ(eprosima::fastrtps::rtps::IPLocator::toIPv4string(locator), "10.1.2.3");
  EXPECT_EQ(locator.port, 0u);

  options.initial_peers = {"10.9.9.9:7500"};
  qos = MakeParticipantQos(options);
  ASSERT_EQ(qos.wire_protocol().builtin.initialPeersList.size(), 1u);
  EXPECT_EQ(qos.wire_protocol().builtin.initialPeersList.begin()->port, 7500u);

  // Shared memory only: no UDP peers.
  options.transport = Transport::kShm;
  EXPECT_TRUE(MakeParticipantQos(options).wire_protocol().builtin.initialPeersList.empty());

  ::setenv(kPeersEnvVar, "nonsense", 1);
  options.transport = Transport::kUdp;
  options.initial_peers.clear();
  EXPECT_THROW(MakeParticipantQos(options), ConfigError);
  ::unsetenv(kPeersEnvVar);
  EXPECT_TRUE(MakeParticipantQos(options).wire_protocol().builtin.initialPeersList.empty());
}

}  // namespace
}  // namespace vtp::dds
