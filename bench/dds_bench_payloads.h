#pragma once
/// @file
/// dds_bench's payloads (a ContactSet with 8 contacts, a Twist), its clock, and the
/// stage that only owns ports, shared by dds_bench.cpp and dds_bench_codec.cpp.

#include <cstddef>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

#include "pipeline/clock.h"
#include "pipeline/fixed_string.h"
#include "pipeline/stage.h"
#include "stages/fusion/fusion_types.h"
#include "stages/tactile/tactile_frame.h"

namespace dds_bench {

inline vtp::ContactSet MakeContactSet() {
  vtp::ContactSet set;
  set.sensor_id = 1;
  set.count = vtp::ContactSet::kMaxContacts;
  for (int i = 0; i < set.count; ++i) {
    auto& c = set.contacts[static_cast<std::size_t>(i)];
    c.id = i + 1;
    c.x_m = 0.001 * (i + 1.37);
    c.y_m = -0.0021 * (i + 0.71);
    c.force_n = 0.31 * (i + 1);
    c.orientation_rad = 0.1 * i - 0.3;
    c.eccentricity = 0.05 * i + 0.013;
    c.area_m2 = 2.5e-5 * (i + 1);
    c.peak_pressure_pa = 1234.5 * (i + 1);
    c.phi_rad = 0.0;
    c.taxels = 3 + i;
    c.shear_x_m = 1e-5 * (i + 0.3);
    c.shear_y_m = -2e-5 * (i + 0.7);
    c.velocity_x_m_s = 0.001 * (i + 0.1);
    c.velocity_y_m_s = -0.0007 * (i + 0.9);
  }
  return set;
}

inline vtp::Twist MakeTwist() {
  vtp::Twist t;
  t.body = vtp::FixedString<32>("tool");
  t.base = vtp::FixedString<32>("world");
  t.expressed_in = vtp::FixedString<32>("world");
  t.linear_m_s = {0.011, -0.022, 0.033};
  t.angular_rad_s = {0.1, 0.2, -0.3};
  return t;
}

template <class T>
T MakePayload() {
  if constexpr (std::is_same_v<T, vtp::ContactSet>) {
    return MakeContactSet();
  } else {
    return MakeTwist();
  }
}

/// A stage that only owns ports (the bench plays the graph around DdsPublish).
class PortOwner final : public vtp::Stage {
 public:
  explicit PortOwner(std::string name, const vtp::Clock& clock) {
    set_name(std::move(name));
    set_clock(&clock);
  }
  std::string_view kind() const override { return "BenchPorts"; }
  void Process() override {}
};

inline const vtp::SteadyClock& BenchClock() {
  static const vtp::SteadyClock clock;
  return clock;
}

}  // namespace dds_bench
