// Once warm, moving a message between ports and bytes allocates nothing: the wire
// types reuse per-thread protobuf objects and the caller's byte buffer. Its own binary,
// because it replaces the global operator new to count allocations.

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "pipeline/clock.h"
#include "schemas/fusion_convert.h"
#include "schemas/tactile_convert.h"
#include "wire/contact_set_wire.h"
#include "wire/twist_wire.h"
#include "wire/wire_type.h"

namespace {
std::atomic<long> g_allocations{0};
// Out of line, so GCC does not pair an inlined free() with the builtin operator new and
// report a mismatch (-Wmismatched-new-delete, a false positive here).
[[gnu::noinline]] void Release(void* p) noexcept { std::free(p); }
}  // namespace

void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { Release(p); }
void operator delete(void* p, std::size_t) noexcept { Release(p); }

namespace vtp::io {
namespace {

struct Holder final : Stage {
  std::string_view kind() const override { return "Holder"; }
  void Process() override {}
};

template <class T>
long AllocationsPerLoop(const T& payload, int loops) {
  const WireType& type = *FindWireType(T::kTypeName);
  SimulatedClock clock;
  Holder producer, reader, writer, collector;
  for (Holder* h : {&producer, &reader, &writer, &collector}) h->set_clock(&clock);
  OutputPort<T> out{producer, "out"};
  InputPort<T> in{collector, "in"};
  auto wire_in = type.MakeInput(reader, "in");
  auto wire_out = type.MakeOutput(writer, "out");
  std::vector<std::unique_ptr<EdgeBase>> edges;
  edges.push_back(ConnectPorts(out, *wire_in, 4, Overflow::kBlock));
  edges.push_back(ConnectPorts(*wire_out, in, 4, Overflow::kBlock));
  std::string bytes;
  WireEnvelope env;
  auto message = std::make_unique<Message<T>>();
  auto once = [&] {
    out.Emit(payload, 1);
    EXPECT_TRUE(type.ReadSerialized(*wire_in, "producer.out", "left_sensor", bytes, env));
    EXPECT_TRUE(type.EmitParsed(*wire_out, bytes, env));
    EXPECT_TRUE(in.Read(*message));
  };
  for (int i = 0; i < 3; ++i) once();  // warm: thread_local protos grow their buffers
  const long before = g_allocations.load();
  for (int i = 0; i < loops; ++i) once();
  return g_allocations.load() - before;
}

TEST(WireAllocation, ContactSetAllocatesNothingOnceWarm) {
  ContactSet s;
  s.count = ContactSet::kMaxContacts;
  for (int i = 0; i < s.count; ++i) s.contacts[static_cast<std::size_t>(i)].force_n = i;
  EXPECT_EQ(AllocationsPerLoop(s, 100), 0);
}

TEST(WireAllocation, TactileFrameAllocatesNothingOnceWarm) {
  TactileFrame f;
  f.rows = 32;
  f.cols = 32;
  f.pitch_m = 1e-3;
  EXPECT_EQ(AllocationsPerLoop(f, 100), 0);
}

TEST(WireAllocation, TwistAllocatesNothingOnceWarm) {
  Twist t;
  t.body.assign("tool");
  t.base.assign("world");
  t.expressed_in.assign("world");
  EXPECT_EQ(AllocationsPerLoop(t, 100), 0);
}

TEST(WireAllocation, FullPointCloudAllocatesNothingOnceWarm) {
  auto cloud = std::make_unique<PointCloud>();
  cloud->frame.assign("object");
  cloud->count = PointCloud::kMaxPoints;
  for (auto& p : cloud->points_m) p = Eigen::Vector3f(1, 2, 3);
  EXPECT_EQ(AllocationsPerLoop(*cloud, 20), 0);
}

// The hand-written codecs decode, and reject truncated or broken bytes, without
// allocating; so does the registered type's verdict (codec, then protobuf's arena path).
template <class T>
long DecodeAllocations(const T& payload, bool (*decode)(std::string_view, T&, WireEnvelope&)) {
  const WireType& type = *FindWireType(T::kTypeName);
  SimulatedClock clock;
  Holder producer, reader;
  producer.set_clock(&clock);
  reader.set_clock(&clock);
  OutputPort<T> out{producer, "out"};
  auto wire_in = type.MakeInput(reader, "in");
  const auto edge = ConnectPorts(out, *wire_in, 4, Overflow::kBlock);
  out.Emit(payload, 1);
  std::string bytes;
  WireEnvelope env;
  EXPECT_TRUE(type.ReadSerialized(*wire_in, "producer.out", "left_sensor", bytes, env));
  bytes += std::string("\x1a\x05\x11\x00", 4);  // a broken tail: every prefix is tried
  auto decoded = std::make_unique<T>();
  for (std::size_t n = 0; n <= bytes.size(); ++n) type.Validate({bytes.data(), n});  // warm
  const long before = g_allocations.load();
  int accepted = 0;
  for (std::size_t n = 0; n <= bytes.size(); ++n) {
    accepted += decode({bytes.data(), n}, *decoded, env);
    type.Validate({bytes.data(), n});
  }
  EXPECT_GT(accepted, 0);
  return g_allocations.load() - before;
}

TEST(WireAllocation, CodecDecodeAndRejectAllocateNothing) {
  ContactSet s;
  s.count = ContactSet::kMaxContacts;
  for (int i = 0; i < s.count; ++i) s.contacts[static_cast<std::size_t>(i)].force_n = i + 0.5;
  EXPECT_EQ(DecodeAllocations(s, &DecodeContactSet), 0);
  Twist t;
  t.body.assign("tool");
  t.linear_m_s = {1, 2, 3};
  EXPECT_EQ(DecodeAllocations(t, &DecodeTwist), 0);
}

}  // namespace
}  // namespace vtp::io
