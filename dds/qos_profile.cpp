#include "dds/qos_profile.h"

#include <algorithm>
#include <string>

#include "pipeline/config_error.h"

namespace vtp::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;

// Keep-last history of `depth` on one instance (our topics are keyless).
void SetHistory(int depth, fdds::HistoryQosPolicy* history, fdds::ResourceLimitsQosPolicy* limits) {
  history->kind = fdds::KEEP_LAST_HISTORY_QOS;
  history->depth = depth;
  limits->max_instances = 1;
  limits->max_samples_per_instance = depth;
  limits->max_samples = depth;
  limits->allocated_samples = std::min(depth, 100);
}

fdds::ReliabilityQosPolicyKind ToFastDds(Reliability reliability) {
  return reliability == Reliability::kReliable ? fdds::RELIABLE_RELIABILITY_QOS
                                               : fdds::BEST_EFFORT_RELIABILITY_QOS;
}

fdds::DurabilityQosPolicyKind ToFastDds(Durability durability) {
  return durability == Durability::kTransientLocal ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS
                                                   : fdds::VOLATILE_DURABILITY_QOS;
}

}  // namespace

QosProfile QosProfileByName(std::string_view name, int depth) {
  Require(depth >= 1 && depth <= kMaxQosDepth, "depth", depth,
          "QoS history depth must be in 1.." + std::to_string(kMaxQosDepth));
  QosProfile profile;
  profile.name = std::string(name);
  profile.depth = depth;
  if (name == "sensor") {
    profile.reliability = Reliability::kBestEffort;
    profile.durability = Durability::kVolatile;
  } else if (name == "command") {
    profile.reliability = Reliability::kReliable;
    profile.durability = Durability::kVolatile;
  } else if (name == "state") {
    profile.reliability = Reliability::kReliable;
    profile.durability = Durability::kTransientLocal;
  } else {
    Require(false, "qos", "'" + std::string(name) + "'",
            "unknown QoS profile; allowed: " + std::string(kQosProfileNames));
  }
  return profile;
}

fdds::DataWriterQos ToDataWriterQos(const QosProfile& profile) {
  fdds::DataWriterQos qos = fdds::DATAWRITER_QOS_DEFAULT;
  qos.reliability().kind = ToFastDds(profile.reliability);
  qos.durability().kind = ToFastDds(profile.durability);
  SetHistory(profile.depth, &qos.history(), &qos.resource_limits());
  qos.data_sharing().off();
  qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  if (profile.reliability == Reliability::kReliable) {
    qos.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 100000000);
  }
  return qos;
}

fdds::DataReaderQos ToDataReaderQos(const QosProfile& profile) {
  fdds::DataReaderQos qos = fdds::DATAREADER_QOS_DEFAULT;
  qos.reliability().kind = ToFastDds(profile.reliability);
  qos.durability().kind = ToFastDds(profile.durability);
  SetHistory(profile.depth, &qos.history(), &qos.resource_limits());
  qos.data_sharing().off();
  qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  return qos;
}

}  // namespace vtp::dds
