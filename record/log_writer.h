#pragma once
/// @file
/// LogWriter: writes a .vtlog file (vtlog_format.h, docs/vtlog.md).
///
/// Records are framed and checksummed into a user-space buffer and handed to the
/// kernel with write(2) whenever the buffer is full (records span buffer boundaries),
/// on Flush and on Close. fsync policy:
/// kOnClose (default) fdatasyncs once when the file is closed, so a completed recording
/// survives a power cut; kEveryFlush also syncs on every Flush (the Record stage flushes
/// when its ring runs dry, bounding loss to what arrived since); kNever leaves it to the
/// kernel. Whatever the policy, a writer killed mid-write leaves a file whose complete
/// records a LogReader still returns (the cut record is reported as the tail).

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "record/vtlog_format.h"

namespace vtp::record {

enum class FsyncPolicy { kNever, kOnClose, kEveryFlush };

struct LogWriterOptions {
  std::size_t buffer_bytes = 1 << 20;
  FsyncPolicy fsync = FsyncPolicy::kOnClose;
};

/// The header bytes of a file with these schemas and channels (throws
/// std::invalid_argument on a name longer than 65535 bytes or a repeated channel id).
std::string EncodeHeader(std::string_view descriptor_set, const std::vector<ChannelInfo>& channels);

/// Fills the 24 bytes of a record header for `payload`.
void EncodeRecordHeader(unsigned char* out, std::uint16_t channel, std::int64_t stamp_ns,
                        std::string_view payload);

/// mkdir -p of the folders `path` names before its file name (relative to the working
/// directory when `path` is relative). Throws LogError "cannot create FOLDER: strerror".
void CreateParentFolders(const std::string& path);

class LogWriter {
 public:
  /// Creates (truncates) `path`, and the folders it names that are missing
  /// (CreateParentFolders), and writes the header. Throws LogError naming the file:
  /// "cannot create PATH: strerror", or a write failure (a full disk) for the header.
  LogWriter(const std::string& path, std::string_view descriptor_set,
            const std::vector<ChannelInfo>& channels, LogWriterOptions options = {});
  ~LogWriter();
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  /// Appends one record. `channel` must be one of the header's. Throws LogError when
  /// the kernel refuses the bytes (disk full, file size limit, I/O error); the writer is
  /// then failed(): it writes nothing more (a later Write throws, Flush does nothing,
  /// Close only closes), so the file holds its header and the records before the
  /// failure, the last perhaps cut, which a LogReader reports as the tail.
  void Write(std::uint16_t channel, std::int64_t stamp_ns, std::string_view payload);
  /// Hands the buffered bytes to the kernel (and fdatasyncs under kEveryFlush).
  void Flush();
  /// Flushes, syncs (unless kNever) and closes. Idempotent; the destructor calls it and
  /// swallows errors, so call it to see them.
  void Close();

  const std::string& path() const { return path_; }
  std::uint64_t records_written() const { return records_; }
  /// Bytes in the file so far, header included (buffered bytes counted).
  std::uint64_t bytes_written() const { return bytes_; }
  /// Bytes the kernel accepted (what is in the file whatever happens next).
  std::uint64_t bytes_in_file() const { return written_to_kernel_; }
  /// A write failed (see Write).
  bool failed() const { return failed_; }

 private:
  void Append(const void* data, std::size_t n);
  void WriteAll(const void* data, std::size_t n);
  void Sync();

  std::string path_;
  int fd_ = -1;
  LogWriterOptions options_;
  std::vector<bool> known_channels_;
  std::vector<unsigned char> buffer_;
  std::size_t used_ = 0;
  std::uint64_t records_ = 0;
  std::uint64_t bytes_ = 0;
  std::uint64_t written_to_kernel_ = 0;
  bool failed_ = false;
};

}  // namespace vtp::record
