#pragma once
/// @file
/// The .vtlog byte layout (docs/vtlog.md has the full table). Every integer is
/// little-endian. A file is one header, then records back to back:
///
///   header:  magic[8] version:u16 flags:u16 header_bytes:u32
///            descriptor_set_bytes:u32 descriptor_set[...]
///            channel_count:u32 { id:u16 stream_len:u16 stream[...] type_len:u16 type[...] }*
///            header_crc:u32                  (CRC-32C of every header byte before it)
///   record:  sync:u32 channel:u16 flags:u16 stamp_ns:i64 payload_bytes:u32 crc:u32
///            payload[payload_bytes]          (crc: CRC-32C of bytes 4..19, then payload)

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>

namespace vtp::record {

/// "VTLOG" then CR LF SUB, so a text-mode transfer that rewrites line ends is caught.
inline constexpr char kMagic[8] = {'V', 'T', 'L', 'O', 'G', '\r', '\n', '\x1a'};
inline constexpr std::uint16_t kFormatVersion = 1;

inline constexpr std::size_t kHeaderPrefixBytes = 20;  // magic .. descriptor_set_bytes
/// Limits a reader enforces before allocating anything (a bigger value is damage).
inline constexpr std::uint32_t kMaxHeaderBytes = 64u << 20;
inline constexpr std::uint32_t kMaxPayloadBytes = 64u << 20;

/// Bytes 0..3 of every record: what a reader searches for to resynchronise after damage.
inline constexpr unsigned char kSyncMarker[4] = {0xA5, 'V', 'T', 'R'};
inline constexpr std::size_t kRecordHeaderBytes = 24;
inline constexpr std::size_t kRecordCrcOffset = 20;

/// A stream of the file: records with this channel id carry protobuf messages of `type`.
struct ChannelInfo {
  std::uint16_t id = 0;
  std::string stream;  ///< what was recorded, e.g. "left_calib.frames"
  std::string type;    ///< protobuf full name, e.g. "vtp.v1.TactileFrame"
};

/// A problem with a log file: names the file and the byte offset.
class LogError : public std::runtime_error {
 public:
  LogError(const std::string& file, std::uint64_t offset, const std::string& what)
      : std::runtime_error(file + ": offset " + std::to_string(offset) + ": " + what),
        file_(file),
        offset_(offset) {}
  const std::string& file() const { return file_; }
  std::uint64_t offset() const { return offset_; }

 private:
  std::string file_;
  std::uint64_t offset_;
};

namespace internal {

template <class T>
void PutLe(unsigned char* p, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i) {
    p[i] = static_cast<unsigned char>(static_cast<std::uint64_t>(v) >> (8 * i));
  }
}
template <class T>
T GetLe(const unsigned char* p) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return static_cast<T>(v);
}

}  // namespace internal

}  // namespace vtp::record
