// The hand-written decoders of ContactSet and Twist against protobuf (ParseFromArray +
// FromProto): protobuf's bytes decode to FromProto's result; unknown fields (any wire
// kind, any level, any position) are skipped as protobuf skips them; whatever the decoder
// accepts among mutated, truncated and malformed bytes protobuf accepts with the same
// result; and the registered wire types (codec first, protobuf when it declines) accept
// exactly what protobuf accepts, with protobuf's reason on a reject.

#include <gtest/gtest.h>

#include <google/protobuf/stubs/logging.h>
#include <google/protobuf/unknown_field_set.h>

#include <string>

#include "tests/wire/wire_codec_rig.h"
#include "wire/wire_type.h"

namespace vtp::io::codec_test {
namespace {

/// A length-delimited field of one-byte `tag`.
std::string LengthField(char tag, const std::string& body) {
  std::string out(1, tag);
  std::size_t n = body.size();
  do {
    out += static_cast<char>((n & 0x7f) | (n >= 0x80 ? 0x80 : 0));
    n >>= 7;
  } while (n != 0);
  return out + body;
}

template <class T>
bool RegisteredAccepts(std::string_view bytes, std::string* why = nullptr) {
  return FindWireType(T::kTypeName)->Validate(bytes, why);
}

template <class T>
void ExpectDecodesProtobufBytes(std::uint64_t seed) {
  Rng rng(seed);
  for (int i = 0; i < 20000; ++i) {
    const Message<T> m = RandomMessage(rng, static_cast<const T*>(nullptr), true);
    const std::string bytes = ProtoBytes(m, RandomAscii(rng, 40), RandomAscii(rng, 20));
    const Decoded<T> ref = ProtoDecode<T>(bytes);
    ASSERT_TRUE(ref.ok) << i;
    const Decoded<T> fast = CodecDecode<T>(bytes);
    ASSERT_TRUE(fast.ok) << T::kTypeName << " sample " << i << " declined";
    ASSERT_TRUE(Same(fast.payload, ref.payload)) << i;
    ASSERT_TRUE(SameEnvelope(fast.envelope, ref.envelope)) << i;
  }
}

TEST(WireCodecDecode, ContactSetDecodesAsFromProto) { ExpectDecodesProtobufBytes<ContactSet>(11); }
TEST(WireCodecDecode, TwistDecodesAsFromProto) { ExpectDecodesProtobufBytes<Twist>(12); }

TEST(WireCodecDecode, NonFiniteAndOutOfRangeAreRejectedWithFromProtosReason) {
  Rng rng(13);
  for (int field = 0; field < 12; ++field) {
    v1::ContactSet proto;
    v1::ContactSet::Contact* c = proto.add_contacts();
    proto.add_contacts()->set_x_m(1);
    const google::protobuf::Reflection* r = c->GetReflection();
    // Contact's doubles are fields 2..9 and 11..14.
    const int number = field < 8 ? field + 2 : field + 3;
    r->SetDouble(c, c->GetDescriptor()->FindFieldByNumber(number),
                 field % 2 ? std::numeric_limits<double>::infinity() : std::nan(""));
    const std::string bytes = proto.SerializeAsString();
    EXPECT_FALSE(CodecDecode<ContactSet>(bytes).ok) << number;
    std::string why;
    EXPECT_FALSE(RegisteredAccepts<ContactSet>(bytes, &why)) << number;
    EXPECT_NE(why.find("ContactSet.contacts"), std::string::npos) << why;
  }
  v1::ContactSet negative;
  negative.add_contacts()->set_taxels(-1);
  std::string why;
  EXPECT_FALSE(CodecDecode<ContactSet>(negative.SerializeAsString()).ok);
  EXPECT_FALSE(RegisteredAccepts<ContactSet>(negative.SerializeAsString(), &why));
  EXPECT_NE(why.find("taxels -1"), std::string::npos) << why;
  v1::ContactSet nine;
  for (int i = 0; i < 9; ++i) nine.add_contacts();
  EXPECT_FALSE(CodecDecode<ContactSet>(nine.SerializeAsString()).ok);
  EXPECT_FALSE(RegisteredAccepts<ContactSet>(nine.SerializeAsString(), &why));
  EXPECT_EQ(why, "ContactSet.contacts: 9 entries, at most 8");

  v1::Twist twist;
  twist.mutable_angular_rad_s()->set_z(std::nan(""));
  EXPECT_FALSE(CodecDecode<Twist>(twist.SerializeAsString()).ok);
  EXPECT_FALSE(RegisteredAccepts<Twist>(twist.SerializeAsString(), &why));
  EXPECT_EQ(why, "Twist.angular_rad_s: not finite");
  twist.Clear();
  twist.set_base(std::string(32, 'b'));
  EXPECT_FALSE(CodecDecode<Twist>(twist.SerializeAsString()).ok);
  EXPECT_FALSE(RegisteredAccepts<Twist>(twist.SerializeAsString(), &why));
  EXPECT_NE(why.find("Twist.base"), std::string::npos) << why;
  twist.set_base(std::string(31, 'b'));
  EXPECT_TRUE(CodecDecode<Twist>(twist.SerializeAsString()).ok);
}

TEST(WireCodecDecode, UnknownFieldsAreSkippedAsProtobufDoes) {
  v1::ContactSet proto;
  proto.mutable_header()->set_seq(5);
  proto.set_sensor_id(3);
  for (int i = 0; i < 3; ++i) {
    v1::ContactSet::Contact* c = proto.add_contacts();
    c->set_id(i + 1);
    c->set_x_m(0.5 * i);
    c->set_velocity_y_m_s(-2);
  }
  // Unknown fields of every kind, after the known ones, at every level.
  for (google::protobuf::Message* m :
       {static_cast<google::protobuf::Message*>(&proto),
        static_cast<google::protobuf::Message*>(proto.mutable_header()),
        static_cast<google::protobuf::Message*>(proto.mutable_contacts(1))}) {
    google::protobuf::UnknownFieldSet* u = m->GetReflection()->MutableUnknownFields(m);
    u->AddVarint(99, 1ull << 60);
    u->AddFixed32(15, 7);
    u->AddFixed64(2000, 9);
    u->AddLengthDelimited(16, "abc");
  }
  std::string bytes = proto.SerializeAsString();
  ASSERT_TRUE(CodecDecode<ContactSet>(bytes).ok);
  EXPECT_TRUE(CodecAgrees<ContactSet>(bytes));
  // Known fields with another wire kind are unknown to protobuf: x_m (2) as a varint,
  // sensor_id (2) as fixed64, contacts (3) as fixed32, header (1) as a varint.
  const std::string contact = std::string("\x08\x07\x10\x05", 4) +
                              v1::ContactSet::Contact().SerializeAsString() +
                              std::string("\x11\x00\x00\x00\x00\x00\x00\xf0\x3f", 9);
  bytes += LengthField('\x1a', contact) + std::string("\x11\1\2\3\4\5\6\7\x08", 9) +
           std::string("\x1d\1\2\3\4", 5) + std::string("\x08\x2a", 2);
  // An unknown field between a contact's known fields, and one before the header.
  bytes = std::string("\xa8\x1f\x01", 3) + bytes +
          LengthField('\x1a', std::string("\x11\0\0\0\0\0\0\0\x40", 9) + "\x78\x01" +
                                  std::string("\x19\0\0\0\0\0\0\0\x40", 9));
  const Decoded<ContactSet> fast = CodecDecode<ContactSet>(bytes);
  ASSERT_TRUE(fast.ok);
  EXPECT_TRUE(CodecAgrees<ContactSet>(bytes));
  EXPECT_EQ(fast.payload.count, 5);
  EXPECT_EQ(fast.payload.contacts[3].id, 7);
  EXPECT_EQ(fast.payload.contacts[3].x_m, 1.0);
  EXPECT_EQ(fast.payload.contacts[4].y_m, 2.0);

  v1::Twist twist;
  twist.set_body("tool");
  twist.mutable_linear_m_s()->set_y(3);
  google::protobuf::UnknownFieldSet* u =
      twist.mutable_linear_m_s()->GetReflection()->MutableUnknownFields(twist.mutable_linear_m_s());
  u->AddVarint(4, 1);
  u->AddLengthDelimited(1, "xx");                                         // x as a length: unknown
  twist.GetReflection()->MutableUnknownFields(&twist)->AddFixed32(2, 5);  // body as fixed32
  const std::string twist_bytes = twist.SerializeAsString();
  ASSERT_TRUE(CodecDecode<Twist>(twist_bytes).ok);
  EXPECT_TRUE(CodecAgrees<Twist>(twist_bytes));
}

TEST(WireCodecDecode, RepeatedSingularFieldsMergeAsProtobuf) {
  // Concatenated messages merge: scalars and strings last-wins, sub-messages merge.
  v1::Twist a, b;
  a.set_body("first");
  a.mutable_linear_m_s()->set_x(1);
  a.mutable_linear_m_s()->set_y(2);
  a.mutable_header()->set_seq(9);
  b.set_body("second");
  b.mutable_linear_m_s()->set_y(5);
  b.mutable_header()->set_stamp_ns(-4);
  const std::string bytes = a.SerializeAsString() + b.SerializeAsString();
  const Decoded<Twist> fast = CodecDecode<Twist>(bytes);
  ASSERT_TRUE(fast.ok);
  EXPECT_TRUE(CodecAgrees<Twist>(bytes));
  EXPECT_EQ(fast.payload.body.view(), "second");
  EXPECT_EQ(fast.payload.linear_m_s.x(), 1.0);
  EXPECT_EQ(fast.payload.linear_m_s.y(), 5.0);
  EXPECT_EQ(fast.envelope.seq, 9u);
  EXPECT_EQ(fast.envelope.stamp_ns, -4);
}

template <class T>
Message<T> FullMessage() {
  Rng rng(21);
  Message<T> m = RandomMessage(rng, static_cast<const T*>(nullptr), true);
  if constexpr (std::is_same_v<T, ContactSet>) m.payload.count = ContactSet::kMaxContacts;
  return m;
}

// Every prefix of a full message: the codec agrees with protobuf or declines, and the
// registered type's verdict is protobuf's.
template <class T>
void ExpectTruncationsAsProtobuf() {
  const std::string bytes = ProtoBytes(FullMessage<T>(), "stage.port", "frame");
  for (std::size_t n = 0; n <= bytes.size(); ++n) {
    const std::string_view cut(bytes.data(), n);
    ASSERT_TRUE(CodecAgrees<T>(cut)) << n;
    ASSERT_EQ(RegisteredAccepts<T>(cut), ProtoDecode<T>(cut).ok) << n;
  }
}

TEST(WireCodecDecode, TruncationsAtEveryByteAsProtobuf) {
  ExpectTruncationsAsProtobuf<ContactSet>();
  ExpectTruncationsAsProtobuf<Twist>();
}

TEST(WireCodecDecode, MalformedBytesAreRejected) {
  google::protobuf::LogSilencer quiet;
  const std::string bad[] = {
      std::string("\x10") + std::string(11, '\xff'),   // varint past 10 bytes
      std::string("\x16\x01", 2),                      // wire kind 6
      std::string("\x17\x01", 2),                      // wire kind 7
      std::string("\x00\x01", 2),                      // field 0
      std::string("\x1a\x10\x08\x01", 4),              // length past the end
      std::string("\x1a\xff\xff\xff\xff\x0f", 6),      // length 4 GiB
      std::string("\x1a\x80\x80\x80\x80\x80\x01", 7),  // length in 7 bytes
      std::string("\x0a\x02\x22\x05", 4),              // header string cut
      std::string("\x1a\x03\x11\x00\x00", 5),          // contact's double cut
      std::string("\x1c", 1),                          // end group, no start
      std::string("\x1b\x08\x01", 3),                  // start group, no end
      std::string("\x0a\x03\x22\x01\xff", 5),          // frame_id not UTF-8
      std::string("\xff\xff\xff\xff\xff\xff\x01", 7),  // tag past 32 bits
      // protobuf drops a 10th varint byte's bits past 64; the codec declines, and the
      // registered type then takes protobuf's verdict
      std::string("\x10") + std::string(9, '\xff') + "\x7f",
  };
  for (const std::string& bytes : bad) {
    EXPECT_TRUE(CodecAgrees<ContactSet>(bytes)) << testing::PrintToString(bytes);
    EXPECT_TRUE(CodecAgrees<Twist>(bytes));
    EXPECT_EQ(RegisteredAccepts<ContactSet>(bytes), ProtoDecode<ContactSet>(bytes).ok);
    EXPECT_EQ(RegisteredAccepts<Twist>(bytes), ProtoDecode<Twist>(bytes).ok);
  }
  for (int i = 0; i < 10; ++i) {  // the plainly broken ones are rejected outright
    EXPECT_FALSE(RegisteredAccepts<ContactSet>(bad[i])) << i;
    EXPECT_FALSE(CodecDecode<ContactSet>(bad[i]).ok) << i;
  }
}

TEST(WireCodecDecode, NonAsciiUtf8GoesTheProtobufWay) {
  google::protobuf::LogSilencer quiet;
  v1::Twist twist;
  twist.set_body("caf\xc3\xa9");  // valid UTF-8: the codec declines, protobuf accepts
  const std::string bytes = twist.SerializeAsString();
  EXPECT_FALSE(CodecDecode<Twist>(bytes).ok);
  EXPECT_TRUE(RegisteredAccepts<Twist>(bytes));
  std::string broken = bytes;
  broken[broken.size() - 1] = '\xff';  // no longer UTF-8: protobuf's verdict
  EXPECT_FALSE(CodecDecode<Twist>(broken).ok);
  EXPECT_EQ(RegisteredAccepts<Twist>(broken), ProtoDecode<Twist>(broken).ok);
}

// Random mutations of valid messages: flips, cuts, insertions, deletions, splices.
template <class T>
void ExpectMutationsAsProtobuf(std::uint64_t seed) {
  google::protobuf::LogSilencer quiet;
  Rng rng(seed);
  int accepted = 0;
  constexpr int kCases = 30000;
  for (int i = 0; i < kCases; ++i) {
    std::string bytes =
        ProtoBytes(RandomMessage(rng, static_cast<const T*>(nullptr), true), "s.out", "f");
    const int edits = 1 + static_cast<int>(rng() % 3);
    for (int e = 0; e < edits && !bytes.empty(); ++e) {
      const std::size_t at = rng() % bytes.size();
      switch (rng() % 5) {
        case 0:
          bytes[at] = static_cast<char>(rng());
          break;
        case 1:
          bytes[at] ^= static_cast<char>(1 << (rng() % 8));
          break;
        case 2:
          bytes.insert(at, 1, static_cast<char>(rng()));
          break;
        case 3:
          bytes.erase(at, 1 + rng() % 4);
          break;
        default:
          bytes.resize(at);
          break;
      }
    }
    const bool ok = ProtoDecode<T>(bytes).ok;
    ASSERT_TRUE(CodecAgrees<T>(bytes)) << testing::PrintToString(bytes);
    ASSERT_EQ(RegisteredAccepts<T>(bytes), ok) << testing::PrintToString(bytes);
    accepted += CodecDecode<T>(bytes).ok;
  }
  // Many mutations leave a valid message (a changed double); the codec takes those.
  EXPECT_GT(accepted, kCases / 10);
}

TEST(WireCodecDecode, ContactSetMutationsAsProtobuf) { ExpectMutationsAsProtobuf<ContactSet>(31); }
TEST(WireCodecDecode, TwistMutationsAsProtobuf) { ExpectMutationsAsProtobuf<Twist>(32); }

}  // namespace
}  // namespace vtp::io::codec_test
