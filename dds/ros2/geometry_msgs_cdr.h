#pragma once
/// @file
/// XCDR1 (plain CDR) serialization of the geometry_msgs types, as rosidl_typesupport_fastrtps
/// and fastddsgen -typeros2 lay them out, written with fastcdr in DDS_CDR mode.
///
/// A sample is the 4-byte encapsulation header (`00 01 00 00`, CDR_LE) and the CDR body;
/// alignment is relative to the body (fastcdr resets it after the header). Body of a
/// XxxStamped with a frame_id of n bytes:
///
///     0   int32  header.stamp.sec
///     4   uint32 header.stamp.nanosec
///     8   uint32 length of frame_id, n + 1 (the terminating NUL counts)
///     12  n + 1 chars of frame_id, NUL included
///     ... padding to the next multiple of 8
///     A   the doubles of the body, 8 bytes each, in .msg order, A = align8(13 + n)
///         (TwistStamped: linear.xyz, angular.xyz; PoseStamped: position.xyz,
///          orientation.xyzw; WrenchStamped: force.xyz, torque.xyz)
///
/// There are no keys and nothing is optional or bounded; the only variable part is the
/// frame_id, which vtpipe limits to kMaxFrameIdBytes so that every sample has a known
/// maximum size.

#include <cstdint>

#include <fastcdr/Cdr.h>

#include "dds/ros2/geometry_msgs.h"

namespace vtp::dds::ros2 {

/// Longest frame_id accepted (as fastddsgen's default bound for unbounded strings).
inline constexpr std::uint32_t kMaxFrameIdBytes = 255;
/// Encapsulation header bytes before the CDR body.
inline constexpr std::uint32_t kEncapsulationBytes = 4;

/// Number of doubles after the header, per type.
template <class T>
inline constexpr std::uint32_t kBodyDoubles = 0;
template <>
inline constexpr std::uint32_t kBodyDoubles<TwistStamped> = 6;
template <>
inline constexpr std::uint32_t kBodyDoubles<PoseStamped> = 7;
template <>
inline constexpr std::uint32_t kBodyDoubles<WrenchStamped> = 6;

/// Body offset of the first double for a frame_id of `frame_id_bytes` bytes.
constexpr std::uint32_t FirstDoubleOffset(std::uint32_t frame_id_bytes) {
  const std::uint32_t end = 12 + frame_id_bytes + 1;
  return (end + 7) / 8 * 8;
}

/// Serialized size, encapsulation included, of a sample with that frame_id length.
template <class T>
constexpr std::uint32_t SerializedSampleBytes(std::uint32_t frame_id_bytes) {
  return kEncapsulationBytes + FirstDoubleOffset(frame_id_bytes) + 8 * kBodyDoubles<T>;
}

/// Body only (the caller writes or reads the encapsulation). Throw
/// eprosima::fastcdr::exception::Exception when the buffer is too short.
void Serialize(eprosima::fastcdr::Cdr& cdr, const TwistStamped& message);
void Serialize(eprosima::fastcdr::Cdr& cdr, const PoseStamped& message);
void Serialize(eprosima::fastcdr::Cdr& cdr, const WrenchStamped& message);
void Deserialize(eprosima::fastcdr::Cdr& cdr, TwistStamped& message);
void Deserialize(eprosima::fastcdr::Cdr& cdr, PoseStamped& message);
void Deserialize(eprosima::fastcdr::Cdr& cdr, WrenchStamped& message);

}  // namespace vtp::dds::ros2
