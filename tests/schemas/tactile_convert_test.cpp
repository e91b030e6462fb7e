#include "schemas/tactile_convert.h"

#include <gtest/gtest.h>

#include "tests/schemas/round_trip.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <string>

namespace vtp {
namespace {

using testing::RoundTrip;

TactileFrame CalibratedCylinder() {
  TactileFrame f;
  f.sensor_id = 7;
  f.rows = 3;
  f.cols = 5;
  f.pitch_m = 2.5e-3;
  f.unit = TactileUnit::kPressurePa;
  f.layout = TactileLayout::kCylinder;
  f.radius_m = 0.011;
  for (int i = 0; i < f.size(); ++i) f.values[static_cast<std::size_t>(i)] = 100.5f * i - 3.f;
  return f;
}

TEST(TactileConvert, FrameRoundTripsBitForBit) {
  TactileFrame in = CalibratedCylinder();
  in.values[4] = std::numeric_limits<float>::quiet_NaN();  // a dead taxel travels as is
  in.values[5] = -0.0f;
  const TactileFrame out = RoundTrip<TactileFrame, v1::TactileFrame>(in);
  EXPECT_EQ(out.sensor_id, 7u);
  EXPECT_EQ(out.rows, 3);
  EXPECT_EQ(out.cols, 5);
  EXPECT_EQ(out.pitch_m, in.pitch_m);
  EXPECT_EQ(out.unit, TactileUnit::kPressurePa);
  EXPECT_EQ(out.layout, TactileLayout::kCylinder);
  EXPECT_EQ(out.radius_m, in.radius_m);
  EXPECT_EQ(std::memcmp(out.values.data(), in.values.data(), sizeof(float) * 15), 0);
  EXPECT_TRUE(std::isnan(out.values[4]));
  EXPECT_TRUE(std::signbit(out.values[5]));
}

TEST(TactileConvert, FullAndEmptyFrames) {
  TactileFrame full;
  full.rows = 32;
  full.cols = 32;
  full.pitch_m = 1e-3;
  for (int i = 0; i < kMaxTaxels; ++i) full.values[static_cast<std::size_t>(i)] = float(i);
  const TactileFrame out = RoundTrip<TactileFrame, v1::TactileFrame>(full);
  EXPECT_EQ(out.values, full.values);
  EXPECT_EQ(out.unit, TactileUnit::kRawCounts);
  const TactileFrame empty = RoundTrip<TactileFrame, v1::TactileFrame>(TactileFrame{});
  EXPECT_EQ(empty.size(), 0);
}

TEST(TactileConvert, FromProtoClearsTaxelsBeyondTheFrame) {
  v1::TactileFrame proto;
  ToProto(CalibratedCylinder(), &proto);
  TactileFrame out;
  out.values.fill(9.f);
  ASSERT_TRUE(FromProto(proto, &out));
  EXPECT_EQ(out.values[15], 0.f);
  EXPECT_EQ(out.values[kMaxTaxels - 1], 0.f);
}

TEST(TactileConvert, RejectsFramesTheArrayCannotHold) {
  TactileFrame out;
  out.rows = 42;  // untouched on rejection
  std::string why;
  v1::TactileFrame big;
  big.set_rows(33);
  big.set_cols(32);
  big.mutable_values()->Resize(33 * 32, 1.f);
  EXPECT_FALSE(FromProto(big, &out, &why));
  EXPECT_NE(why.find("1056 taxels, at most 1024"), std::string::npos) << why;
  EXPECT_EQ(out.rows, 42);

  v1::TactileFrame overflow;  // rows * cols overflows int32
  overflow.set_rows(1 << 20);
  overflow.set_cols(1 << 20);
  EXPECT_FALSE(FromProto(overflow, &out, &why));

  v1::TactileFrame negative;
  negative.set_rows(-1);
  negative.set_cols(-4);
  negative.mutable_values()->Resize(4, 1.f);
  EXPECT_FALSE(FromProto(negative, &out, &why));

  v1::TactileFrame mismatch;
  mismatch.set_rows(2);
  mismatch.set_cols(2);
  mismatch.mutable_values()->Resize(5, 1.f);
  EXPECT_FALSE(FromProto(mismatch, &out, &why));
  EXPECT_NE(why.find("5 values for 2x2"), std::string::npos) << why;

  v1::TactileFrame bad_unit;
  bad_unit.set_unit(static_cast<v1::TactileUnit>(9));
  EXPECT_FALSE(FromProto(bad_unit, &out, &why));
  EXPECT_NE(why.find("TactileFrame.unit"), std::string::npos) << why;

  v1::TactileFrame nan_pitch;
  nan_pitch.set_pitch_m(std::nan(""));
  EXPECT_FALSE(FromProto(nan_pitch, &out, &why));
  EXPECT_NE(why.find("pitch_m"), std::string::npos) << why;
  EXPECT_EQ(out.rows, 42);
}

ContactSet TwoContacts() {
  ContactSet s;
  s.sensor_id = 3;
  s.count = 2;
  for (int i = 0; i < 2; ++i) {
    ContactSet::Contact& c = s.contacts[static_cast<std::size_t>(i)];
    c.id = 10 + i;
    c.x_m = 0.001 * (i + 1);
    c.y_m = -0.002 * (i + 1);
    c.force_n = 1.25 + i;
    c.orientation_rad = 0.3 - i;
    c.eccentricity = 0.5;
    c.area_m2 = 1e-5;
    c.peak_pressure_pa = 2e4;
    c.phi_rad = 0.1;
    c.taxels = 9 + i;
    c.shear_x_m = 1e-4;
    c.shear_y_m = -2e-4;
    c.velocity_x_m_s = 0.01;
    c.velocity_y_m_s = -0.02;
  }
  return s;
}

void ExpectSameContact(const ContactSet::Contact& a, const ContactSet::Contact& b) {
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.x_m, b.x_m);
  EXPECT_EQ(a.y_m, b.y_m);
  EXPECT_EQ(a.force_n, b.force_n);
  EXPECT_EQ(a.orientation_rad, b.orientation_rad);
  EXPECT_EQ(a.eccentricity, b.eccentricity);
  EXPECT_EQ(a.area_m2, b.area_m2);
  EXPECT_EQ(a.peak_pressure_pa, b.peak_pressure_pa);
  EXPECT_EQ(a.phi_rad, b.phi_rad);
  EXPECT_EQ(a.taxels, b.taxels);
  EXPECT_EQ(a.shear_x_m, b.shear_x_m);
  EXPECT_EQ(a.shear_y_m, b.shear_y_m);
  EXPECT_EQ(a.velocity_x_m_s, b.velocity_x_m_s);
  EXPECT_EQ(a.velocity_y_m_s, b.velocity_y_m_s);
}

TEST(TactileConvert, ContactSetRoundTrips) {
  const ContactSet in = TwoContacts();
  const ContactSet out = RoundTrip<ContactSet, v1::ContactSet>(in);
  EXPECT_EQ(out.sensor_id, 3u);
  ASSERT_EQ(out.count, 2);
  for (int i = 0; i < 2; ++i) ExpectSameContact(out.contacts[i], in.contacts[i]);
  EXPECT_EQ(out.contacts[2].id, 0);  // reset beyond count
  EXPECT_EQ(out.contacts[2].force_n, 0.0);
}

TEST(TactileConvert, FullContactSetRoundTripsAndOneMoreIsRejected) {
  ContactSet in;
  in.count = ContactSet::kMaxContacts;
  for (int i = 0; i < in.count; ++i) in.contacts[static_cast<std::size_t>(i)].id = i;
  const ContactSet out = RoundTrip<ContactSet, v1::ContactSet>(in);
  EXPECT_EQ(out.count, ContactSet::kMaxContacts);
  EXPECT_EQ(out.contacts[7].id, 7);

  v1::ContactSet proto;
  ToProto(in, &proto);
  proto.add_contacts();
  ContactSet rejected;
  std::string why;
  EXPECT_FALSE(FromProto(proto, &rejected, &why));
  EXPECT_NE(why.find("9 entries, at most 8"), std::string::npos) << why;
  EXPECT_EQ(rejected.count, 0);
}

TEST(TactileConvert, ToProtoClampsACorruptCount) {
  ContactSet in;
  in.count = 1000;  // never read past the array
  v1::ContactSet proto;
  ToProto(in, &proto);
  EXPECT_EQ(proto.contacts_size(), ContactSet::kMaxContacts);
  in.count = -3;
  ToProto(in, &proto);
  EXPECT_EQ(proto.contacts_size(), 0);  // a reused proto is cleared
}

TEST(TactileConvert, ContactSetRejectsNonFiniteAndNegativeTaxels) {
  v1::ContactSet proto;
  ToProto(TwoContacts(), &proto);
  proto.mutable_contacts(1)->set_force_n(std::numeric_limits<double>::infinity());
  ContactSet out;
  std::string why;
  EXPECT_FALSE(FromProto(proto, &out, &why));
  EXPECT_NE(why.find("must be finite"), std::string::npos) << why;
  ToProto(TwoContacts(), &proto);
  proto.mutable_contacts(0)->set_taxels(-1);
  EXPECT_FALSE(FromProto(proto, &out, &why));
}

TEST(TactileConvert, ContactTruthRoundTripsAndRejectsOversize) {
  ContactTruth in;
  in.count = ContactTruth::kMaxContacts;
  for (int i = 0; i < in.count; ++i) {
    ContactTruth::Contact& c = in.contacts[static_cast<std::size_t>(i)];
    c.x_m = 0.001 * i;
    c.y_m = 0.002;
    c.force_n = 2.0 + i;
    c.orientation_rad = -0.7;
    c.area_m2 = 3e-6;
    c.slipping = i % 2 == 1;
    c.id = i;
    c.shear_x_n = 0.1;
    c.shear_y_n = -0.2;
    c.velocity_x_m_s = 0.03;
    c.velocity_y_m_s = -0.04;
  }
  const ContactTruth out = RoundTrip<ContactTruth, v1::ContactTruth>(in);
  ASSERT_EQ(out.count, 4);
  for (int i = 0; i < 4; ++i) {
    const auto& a = in.contacts[static_cast<std::size_t>(i)];
    const auto& b = out.contacts[static_cast<std::size_t>(i)];
    EXPECT_EQ(a.x_m, b.x_m);
    EXPECT_EQ(a.y_m, b.y_m);
    EXPECT_EQ(a.force_n, b.force_n);
    EXPECT_EQ(a.orientation_rad, b.orientation_rad);
    EXPECT_EQ(a.area_m2, b.area_m2);
    EXPECT_EQ(a.slipping, b.slipping);
    EXPECT_EQ(a.id, b.id);
    EXPECT_EQ(a.shear_x_n, b.shear_x_n);
    EXPECT_EQ(a.shear_y_n, b.shear_y_n);
    EXPECT_EQ(a.velocity_x_m_s, b.velocity_x_m_s);
    EXPECT_EQ(a.velocity_y_m_s, b.velocity_y_m_s);
  }
  v1::ContactTruth proto;
  ToProto(in, &proto);
  proto.add_contacts();
  ContactTruth rejected;
  EXPECT_FALSE(FromProto(proto, &rejected));
  proto.mutable_contacts()->RemoveLast();
  proto.mutable_contacts(0)->set_x_m(std::nan(""));
  EXPECT_FALSE(FromProto(proto, &rejected));
}

TEST(TactileConvert, EventRoundTripsEveryKindAndFlag) {
  for (int kind = 0; kind <= static_cast<int>(TactileEvent::Kind::kOver); ++kind) {
    TactileEvent in;
    in.sensor_id = 2;
    in.kind = static_cast<TactileEvent::Kind>(kind);
    in.contact_id = 5;
    in.flags = kFlagTouch | kFlagSlip | (kind == 4 ? kFlagOver : 0u);
    in.force_n = 3.5;
    const TactileEvent out = RoundTrip<TactileEvent, v1::TactileEvent>(in);
    EXPECT_EQ(out.sensor_id, in.sensor_id);
    EXPECT_EQ(out.kind, in.kind);
    EXPECT_EQ(out.contact_id, in.contact_id);
    EXPECT_EQ(out.flags, in.flags);
    EXPECT_EQ(out.force_n, in.force_n);
  }
}

TEST(TactileConvert, EventRejectsUnknownKindAndFlagBits) {
  TactileEvent out;
  std::string why;
  v1::TactileEvent proto;
  proto.set_kind(static_cast<v1::TactileEvent::Kind>(17));
  EXPECT_FALSE(FromProto(proto, &out, &why));
  EXPECT_NE(why.find("TactileEvent.kind"), std::string::npos) << why;
  proto.set_kind(v1::TactileEvent::KIND_SLIP_STARTED);
  proto.set_flags(1u << 5);
  EXPECT_FALSE(FromProto(proto, &out, &why));
  EXPECT_NE(why.find("TactileEvent.flags"), std::string::npos) << why;
  proto.set_flags(v1::TACTILE_FLAG_SEARCH | v1::TACTILE_FLAG_OVER);
  proto.set_force_n(std::nan(""));
  EXPECT_FALSE(FromProto(proto, &out, &why));
  proto.set_force_n(1.0);
  EXPECT_TRUE(FromProto(proto, &out, &why)) << why;
  EXPECT_EQ(out.kind, TactileEvent::Kind::kSlipStarted);
  EXPECT_EQ(out.flags, kFlagSearch | kFlagOver);
}

}  // namespace
}  // namespace vtp
