#pragma once
/// @file
/// LogReader: reads a .vtlog file (docs/vtlog.md) record by record, holding at most one
/// record (and a 256 KiB read window) in memory.
///
/// A bad header (wrong magic, unsupported version, header CRC mismatch, cut short) is
/// a LogError naming the file and offset. Damage after the header never throws: a
/// record that fails its checks (sync marker, length limit, CRC) is skipped by
/// searching forward for the next sync marker that starts a record passing its CRC, and
/// the skipped span is reported in damage(). When no valid record follows, the span
/// runs to the end of the file and is reported as the tail (`at_tail`): that is what a
/// writer killed mid-record leaves. No length read from the file is trusted before it
/// is checked against the bytes the file actually has, so no allocation exceeds the
/// file's size (or the 64 MiB payload limit).

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "record/vtlog_format.h"

namespace vtp::record {

struct LogHeader {
  std::uint16_t version = 0;
  std::string descriptor_set;  ///< serialized google.protobuf.FileDescriptorSet
  std::vector<ChannelInfo> channels;
  std::uint64_t bytes = 0;  ///< header length: the first record's offset

  /// The channel with this id, or nullptr.
  const ChannelInfo* FindChannel(std::uint16_t id) const;
};

/// One record; `payload` points into the reader and is valid until the next Next().
struct LogRecord {
  std::uint16_t channel = 0;
  std::int64_t stamp_ns = 0;
  std::uint64_t offset = 0;  ///< of the record's sync marker in the file
  std::string_view payload;
};

/// Bytes that were skipped: [offset, offset + bytes).
struct LogDamage {
  std::uint64_t offset = 0;
  std::uint64_t bytes = 0;
  std::string reason;
  bool at_tail = false;  ///< runs to the end of the file (e.g. the writer was killed)
};

class LogReader {
 public:
  /// Opens `path` and reads its header. Throws LogError.
  static std::unique_ptr<LogReader> Open(const std::string& path);
  /// Reads an in-memory file (`bytes` must outlive the reader); `name` labels errors.
  static std::unique_ptr<LogReader> FromBytes(const std::string& name, std::string_view bytes);

  ~LogReader();
  LogReader(const LogReader&) = delete;
  LogReader& operator=(const LogReader&) = delete;

  const std::string& name() const { return name_; }
  const LogHeader& header() const { return header_; }
  std::uint64_t file_bytes() const { return size_; }

  /// The next complete record whose CRC checks; false at the end of the file.
  bool Next(LogRecord& record);
  /// Every damaged span skipped so far, in file order.
  const std::vector<LogDamage>& damage() const { return damage_; }

 private:
  enum class Check { kValid, kBadMarker, kBadLength, kCutShort, kBadCrc };

  LogReader(std::string name, int fd, std::uint64_t size, std::string_view memory);
  void ReadHeader();
  /// Pointer to bytes [offset, offset + n) (which must lie inside the file), or nullptr
  /// when the file turned out shorter.
  const unsigned char* Fetch(std::uint64_t offset, std::size_t n);
  Check Examine(std::uint64_t offset, std::uint32_t& payload_bytes);
  /// Offset of the first valid record at or after `from`, or size_.
  std::uint64_t FindNextValid(std::uint64_t from);

  std::string name_;
  int fd_ = -1;
  std::uint64_t size_ = 0;
  std::string_view memory_;  // FromBytes
  std::vector<unsigned char> window_;
  std::uint64_t window_offset_ = 0;
  std::size_t window_bytes_ = 0;
  LogHeader header_;
  std::uint64_t pos_ = 0;
  std::vector<LogDamage> damage_;
};

}  // namespace vtp::record
