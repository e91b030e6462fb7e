#include "stages/io/contact_sink.h"

#include <gtest/gtest.h>

#include "pipeline/config_error.h"
#include "pipeline/params.h"
#include "tests/testing/expect_config_error.h"
#include "tests/testing/stage_harness.h"

namespace vtp {
namespace {

ContactSet Set(int count, double force_n) {
  ContactSet s;
  s.count = count;
  for (int k = 0; k < count; ++k) {
    auto& c = s.contacts[static_cast<std::size_t>(k)];
    c.id = k + 1;
    c.force_n = force_n;
    c.x_m = 0.01 * k;
  }
  return s;
}

TactileEvent Event(TactileEvent::Kind kind, std::uint32_t flags) {
  TactileEvent e;
  e.kind = kind;
  e.contact_id = 1;
  e.flags = flags;
  e.force_n = 1.0;
  return e;
}

TEST(ContactSink, CountsContactsAndEvents) {
  ContactSink sink(ContactSinkParams{});
  testing::StageHarness h(sink);
  h.Feed("contacts", Set(0, 0));
  h.Feed("contacts", Set(2, 1.5));
  h.Feed("contacts", Set(1, 0.7));
  h.Feed("events", Event(TactileEvent::Kind::kContactMade, kFlagTouch));
  h.Feed("events", Event(TactileEvent::Kind::kSlipStarted, kFlagTouch | kFlagSlip));
  h.ProcessAll();
  EXPECT_EQ(sink.contact_sets(), 3u);
  EXPECT_EQ(sink.contacts_received(), 3u);
  EXPECT_EQ(sink.sets_with_contact(), 2u);
  EXPECT_EQ(sink.events_received(), 2u);
  EXPECT_EQ(sink.slip_starts(), 1u);
  EXPECT_EQ(sink.flags(), kFlagTouch | kFlagSlip);
}

TEST(ContactSink, EventsInputIsOptional) {
  ContactSink sink(ContactSinkParams{});
  testing::StageHarness h(sink);
  h.Feed("contacts", Set(1, 1));
  h.ProcessAll();
  EXPECT_EQ(sink.contact_sets(), 1u);
  EXPECT_EQ(sink.events_received(), 0u);
}

TEST(ContactSink, SkipsMalformedSets) {
  ContactSink sink(ContactSinkParams{});
  testing::StageHarness h(sink);
  ContactSet bad = Set(1, 1);
  bad.count = ContactSet::kMaxContacts + 1;
  h.Feed("contacts", bad);
  h.Feed("contacts", Set(1, 1));
  h.ProcessAll();
  EXPECT_EQ(sink.contact_sets(), 1u);
  EXPECT_EQ(sink.metrics().bad_inputs.Get(), 1u);
}

TEST(ContactSink, ChecksumDependsOnContent) {
  ContactSink a(ContactSinkParams{}), b(ContactSinkParams{}), c(ContactSinkParams{});
  testing::StageHarness ha(a), hb(b), hc(c);
  ha.Feed("contacts", Set(1, 1.0));
  hb.Feed("contacts", Set(1, 1.0));
  hc.Feed("contacts", Set(1, 1.25));
  ha.ProcessAll();
  hb.ProcessAll();
  hc.ProcessAll();
  EXPECT_EQ(a.checksum(), b.checksum());
  EXPECT_NE(a.checksum(), c.checksum());
}

TEST(ContactSink, PrintsWhenAsked) {
  ContactSink sink(ContactSinkParams{1});
  testing::StageHarness h(sink);
  h.Feed("contacts", Set(1, 1.0));
  h.Feed("events", Event(TactileEvent::Kind::kSlipStarted, kFlagTouch | kFlagSlip));
  ::testing::internal::CaptureStdout();
  h.ProcessAll();
  const std::string out = ::testing::internal::GetCapturedStdout();
  EXPECT_NE(out.find("slip_started"), std::string::npos) << out;
  EXPECT_NE(out.find("1 contact"), std::string::npos) << out;
  EXPECT_NE(out.find("TOUCH|SLIP"), std::string::npos) << out;
}

TEST(ContactSink, RejectsNegativePrintEvery) {
  EXPECT_NO_THROW(ValidateParams(ContactSinkParams{0}));
  EXPECT_CONFIG_ERROR(ValidateParams(ContactSinkParams{-1}), "print_every",
                      "print_every = -1: must be >= 0");
}

}  // namespace
}  // namespace vtp
