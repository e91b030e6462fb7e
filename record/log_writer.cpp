#include "record/log_writer.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/uio.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "record/crc32c.h"

namespace vtp::record {

using internal::PutLe;

namespace {

void AppendLe16(std::string& out, std::uint16_t v) {
  unsigned char b[2];
  PutLe(b, v);
  out.append(reinterpret_cast<const char*>(b), 2);
}
void AppendLe32(std::string& out, std::uint32_t v) {
  unsigned char b[4];
  PutLe(b, v);
  out.append(reinterpret_cast<const char*>(b), 4);
}
void AppendName(std::string& out, const std::string& name, const char* what) {
  if (name.size() > 0xFFFF) {
    throw std::invalid_argument(std::string(what) +
                                " longer than 65535 bytes: " + name.substr(0, 64) + "...");
  }
  AppendLe16(out, static_cast<std::uint16_t>(name.size()));
  out += name;
}

}  // namespace

void CreateParentFolders(const std::string& path) {
  // mkdir -p of everything before the last '/': each prefix that ends at a '/'.
  const std::size_t last = path.rfind('/');
  if (last == std::string::npos || last == 0) return;
  for (std::size_t at = path.find('/', 1); at != std::string::npos && at <= last;
       at = path.find('/', at + 1)) {
    if (path[at - 1] == '/') continue;  // "a//b"
    const std::string folder = path.substr(0, at);
    int error = 0;
    if (::mkdir(folder.c_str(), 0755) != 0) {
      error = errno;
      struct stat st {};
      if (error == EEXIST)
        error = ::stat(folder.c_str(), &st) != 0 ? errno : S_ISDIR(st.st_mode) ? 0 : ENOTDIR;
    }
    if (error != 0)
      throw LogError(path, 0, "cannot create " + folder + ": " + std::strerror(error));
  }
}

std::string EncodeHeader(std::string_view descriptor_set,
                         const std::vector<ChannelInfo>& channels) {
  std::string h(kMagic, sizeof kMagic);
  AppendLe16(h, kFormatVersion);
  AppendLe16(h, 0);  // flags
  AppendLe32(h, 0);  // header_bytes, patched below
  if (descriptor_set.size() > kMaxHeaderBytes) {
    throw std::invalid_argument("descriptor set larger than the header limit");
  }
  AppendLe32(h, static_cast<std::uint32_t>(descriptor_set.size()));
  h += descriptor_set;
  AppendLe32(h, static_cast<std::uint32_t>(channels.size()));
  for (std::size_t i = 0; i < channels.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (channels[j].id == channels[i].id) {
        throw std::invalid_argument("channel id " + std::to_string(channels[i].id) + " used twice");
      }
    }
    AppendLe16(h, channels[i].id);
    AppendName(h, channels[i].stream, "stream name");
    AppendName(h, channels[i].type, "type name");
  }
  if (h.size() + 4 > kMaxHeaderBytes) throw std::invalid_argument("header too large");
  unsigned char* p = reinterpret_cast<unsigned char*>(h.data());
  PutLe(p + 12, static_cast<std::uint32_t>(h.size() + 4));
  AppendLe32(h, Crc32c(0, h.data(), h.size()));
  return h;
}

void EncodeRecordHeader(unsigned char* out, std::uint16_t channel, std::int64_t stamp_ns,
                        std::string_view payload) {
  std::memcpy(out, kSyncMarker, 4);
  PutLe(out + 4, channel);
  PutLe(out + 6, std::uint16_t{0});
  PutLe(out + 8, stamp_ns);
  PutLe(out + 16, static_cast<std::uint32_t>(payload.size()));
  std::uint32_t crc = Crc32c(0, out + 4, 16);
  crc = Crc32c(crc, payload.data(), payload.size());
  PutLe(out + kRecordCrcOffset, crc);
}

LogWriter::LogWriter(const std::string& path, std::string_view descriptor_set,
                     const std::vector<ChannelInfo>& channels, LogWriterOptions options)
    : path_(path), options_(options) {
  std::string header;
  try {
    header = EncodeHeader(descriptor_set, channels);
  } catch (const std::invalid_argument& e) {
    throw LogError(path, 0, e.what());
  }
  for (const ChannelInfo& c : channels) {
    if (c.id >= known_channels_.size()) known_channels_.resize(c.id + 1u, false);
    known_channels_[c.id] = true;
  }
  CreateParentFolders(path);
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw LogError(path, 0, "cannot create " + path + ": " + std::strerror(errno));
  buffer_.resize(std::max<std::size_t>(options_.buffer_bytes, 4096));
  // The header goes to the kernel at once: a file is never without its header.
  try {
    WriteAll(header.data(), header.size());
  } catch (const LogError&) {
    ::close(fd_);
    fd_ = -1;
    throw;
  }
  bytes_ = header.size();
}

LogWriter::~LogWriter() {
  try {
    Close();
  } catch (const LogError&) {
  }
}

void LogWriter::WriteAll(const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  while (n > 0) {
    const ssize_t w = ::write(fd_, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      failed_ = true;
      throw LogError(path_, written_to_kernel_,
                     std::string("write failed: ") + std::strerror(errno));
    }
    written_to_kernel_ += static_cast<std::uint64_t>(w);
    p += w;
    n -= static_cast<std::size_t>(w);
  }
}

void LogWriter::Write(std::uint16_t channel, std::int64_t stamp_ns, std::string_view payload) {
  if (fd_ < 0) throw LogError(path_, bytes_, "write after Close");
  if (failed_) throw LogError(path_, written_to_kernel_, "write after an earlier write failure");
  if (channel >= known_channels_.size() || !known_channels_[channel]) {
    throw std::invalid_argument("LogWriter::Write: channel " + std::to_string(channel) +
                                " is not in the header of " + path_);
  }
  if (payload.size() > kMaxPayloadBytes) {
    throw LogError(path_, bytes_,
                   "payload of " + std::to_string(payload.size()) + " bytes exceeds the limit");
  }
  const std::size_t total = kRecordHeaderBytes + payload.size();
  unsigned char head[kRecordHeaderBytes];
  EncodeRecordHeader(head, channel, stamp_ns, payload);
  Append(head, sizeof head);
  Append(payload.data(), payload.size());
  ++records_;
  bytes_ += total;
}

void LogWriter::Append(const void* data, std::size_t n) {
  // The buffer is filled to the brim and written in whole buffers, records spanning
  // buffer boundaries: fixed-size writes, and a kill mid-write cuts a record.
  const auto* p = static_cast<const unsigned char*>(data);
  while (n > 0) {
    const std::size_t take = std::min(n, buffer_.size() - used_);
    std::memcpy(buffer_.data() + used_, p, take);
    used_ += take;
    p += take;
    n -= take;
    if (used_ == buffer_.size()) {
      used_ = 0;
      WriteAll(buffer_.data(), buffer_.size());
    }
  }
}

void LogWriter::Flush() {
  if (fd_ < 0 || failed_) return;
  if (used_ > 0) {
    const std::size_t n = used_;
    used_ = 0;
    WriteAll(buffer_.data(), n);
  }
  if (options_.fsync == FsyncPolicy::kEveryFlush) Sync();
}

void LogWriter::Sync() {
  if (::fdatasync(fd_) != 0 && errno != EINVAL && errno != EROFS) {
    throw LogError(path_, bytes_, std::string("fdatasync failed: ") + std::strerror(errno));
  }
}

void LogWriter::Close() {
  if (fd_ < 0) return;
  const int fd = fd_;
  if (failed_) {  // the error was thrown once; what the kernel took stays as it is
    fd_ = -1;
    ::close(fd);
    return;
  }
  try {
    Flush();
    if (options_.fsync == FsyncPolicy::kOnClose) Sync();
  } catch (...) {
    ::close(fd);
    fd_ = -1;
    throw;
  }
  fd_ = -1;
  if (::close(fd) != 0) {
    throw LogError(path_, bytes_, std::string("close failed: ") + std::strerror(errno));
  }
}

}  // namespace vtp::record
