#include "record/log_reader.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "record/crc32c.h"

namespace vtp::record {

using internal::GetLe;

namespace {

constexpr std::size_t kWindowBytes = 256 << 10;

std::string Hex(const unsigned char* p, std::size_t n) {
  std::string s;
  char b[4];
  for (std::size_t i = 0; i < n; ++i) {
    std::snprintf(b, sizeof b, "%s%02x", i ? " " : "", p[i]);
    s += b;
  }
  return s;
}

}  // namespace

const ChannelInfo* LogHeader::FindChannel(std::uint16_t id) const {
  for (const ChannelInfo& c : channels) {
    if (c.id == id) return &c;
  }
  return nullptr;
}

LogReader::LogReader(std::string name, int fd, std::uint64_t size, std::string_view memory)
    : name_(std::move(name)), fd_(fd), size_(size), memory_(memory) {}

LogReader::~LogReader() {
  if (fd_ >= 0) ::close(fd_);
}

std::unique_ptr<LogReader> LogReader::Open(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw LogError(path, 0, std::string("cannot open: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw LogError(path, 0, "not a regular file");
  }
  std::unique_ptr<LogReader> reader(
      new LogReader(path, fd, static_cast<std::uint64_t>(st.st_size), {}));
  reader->ReadHeader();
  return reader;
}

std::unique_ptr<LogReader> LogReader::FromBytes(const std::string& name, std::string_view bytes) {
  std::unique_ptr<LogReader> reader(new LogReader(name, -1, bytes.size(), bytes));
  reader->ReadHeader();
  return reader;
}

const unsigned char* LogReader::Fetch(std::uint64_t offset, std::size_t n) {
  if (offset > size_ || n > size_ - offset) return nullptr;
  if (fd_ < 0) return reinterpret_cast<const unsigned char*>(memory_.data()) + offset;
  if (offset >= window_offset_ && offset + n <= window_offset_ + window_bytes_) {
    return window_.data() + (offset - window_offset_);
  }
  // n is at most the file's size here, which bounds the allocation.
  const std::size_t want =
      static_cast<std::size_t>(std::min<std::uint64_t>(std::max(n, kWindowBytes), size_ - offset));
  if (window_.size() < want) window_.resize(want);
  std::size_t got = 0;
  while (got < want) {
    const ssize_t r =
        ::pread(fd_, window_.data() + got, want - got, static_cast<off_t>(offset + got));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) break;
    got += static_cast<std::size_t>(r);
  }
  window_offset_ = offset;
  window_bytes_ = got;
  if (got < n) {
    size_ = offset + got;  // the file shrank (or a read error): what is there is the end
    return nullptr;
  }
  return window_.data();
}

void LogReader::ReadHeader() {
  if (size_ < sizeof kMagic) {
    throw LogError(
        name_, 0,
        "file is " + std::to_string(size_) + " bytes, too short to be a .vtlog file (no header)");
  }
  const unsigned char* p = Fetch(0, sizeof kMagic);
  if (p == nullptr || std::memcmp(p, kMagic, sizeof kMagic) != 0) {
    throw LogError(name_, 0,
                   "not a .vtlog file: magic is [" + (p ? Hex(p, sizeof kMagic) : "") +
                       "], expected [" +
                       Hex(reinterpret_cast<const unsigned char*>(kMagic), sizeof kMagic) +
                       "] (\"VTLOG\\r\\n\\x1a\")");
  }
  if (size_ < kHeaderPrefixBytes) {
    throw LogError(name_, size_, "header cut short: the file ends inside the header");
  }
  p = Fetch(0, kHeaderPrefixBytes);
  const auto version = GetLe<std::uint16_t>(p + 8);
  if (version != kFormatVersion) {
    throw LogError(name_, 8,
                   "format version " + std::to_string(version) +
                       " is not supported (this reader reads version " +
                       std::to_string(kFormatVersion) + ")");
  }
  const auto header_bytes = GetLe<std::uint32_t>(p + 12);
  if (header_bytes < kHeaderPrefixBytes + 8 || header_bytes > kMaxHeaderBytes) {
    throw LogError(name_, 12, "header length " + std::to_string(header_bytes) + " is impossible");
  }
  if (header_bytes > size_) {
    throw LogError(name_, 12,
                   "header cut short: it declares " + std::to_string(header_bytes) +
                       " bytes, the file has " + std::to_string(size_));
  }
  p = Fetch(0, header_bytes);
  if (p == nullptr) throw LogError(name_, size_, "header cut short: the file ended while reading");
  const auto stored_crc = GetLe<std::uint32_t>(p + header_bytes - 4);
  const std::uint32_t crc = Crc32c(0, p, header_bytes - 4);
  if (crc != stored_crc) {
    throw LogError(name_, header_bytes - 4,
                   "header CRC mismatch (stored " + std::to_string(stored_crc) + ", computed " +
                       std::to_string(crc) + "): the header is damaged");
  }
  // Fields inside the checked header; lengths are still checked against its size.
  std::uint64_t at = 16;
  const std::uint64_t end = header_bytes - 4;
  auto need = [&](std::uint64_t n, const char* what) {
    if (n > end - at) {
      throw LogError(name_, at, std::string("header field '") + what + "' overruns the header");
    }
  };
  need(4, "descriptor_set_bytes");
  const auto set_bytes = GetLe<std::uint32_t>(p + at);
  at += 4;
  need(set_bytes, "descriptor_set");
  header_.descriptor_set.assign(reinterpret_cast<const char*>(p + at), set_bytes);
  at += set_bytes;
  need(4, "channel_count");
  const auto count = GetLe<std::uint32_t>(p + at);
  at += 4;
  if (count > (end - at) / 6) {
    throw LogError(name_, at - 4, "channel count " + std::to_string(count) + " is impossible");
  }
  auto name = [&](const char* what) {
    need(2, what);
    const auto n = GetLe<std::uint16_t>(p + at);
    at += 2;
    need(n, what);
    std::string s(reinterpret_cast<const char*>(p + at), n);
    at += n;
    return s;
  };
  for (std::uint32_t i = 0; i < count; ++i) {
    ChannelInfo c;
    need(2, "channel id");
    c.id = GetLe<std::uint16_t>(p + at);
    at += 2;
    c.stream = name("stream");
    c.type = name("type");
    if (header_.FindChannel(c.id) != nullptr) {
      throw LogError(name_, at, "channel id " + std::to_string(c.id) + " appears twice");
    }
    header_.channels.push_back(std::move(c));
  }
  if (at != end) throw LogError(name_, at, "unexpected bytes after the channel table");
  header_.version = version;
  header_.bytes = header_bytes;
  pos_ = header_bytes;
}

LogReader::Check LogReader::Examine(std::uint64_t offset, std::uint32_t& payload_bytes) {
  const unsigned char* h = Fetch(offset, kRecordHeaderBytes);
  if (h == nullptr) {
    const std::uint64_t have = size_ > offset ? size_ - offset : 0;
    const unsigned char* partial = Fetch(offset, static_cast<std::size_t>(have));
    const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(have, 4));
    payload_bytes = 0;
    return partial && std::memcmp(partial, kSyncMarker, n) == 0 ? Check::kCutShort
                                                                : Check::kBadMarker;
  }
  if (std::memcmp(h, kSyncMarker, 4) != 0) return Check::kBadMarker;
  payload_bytes = GetLe<std::uint32_t>(h + 16);
  if (payload_bytes > kMaxPayloadBytes) return Check::kBadLength;
  if (kRecordHeaderBytes + payload_bytes > size_ - offset) return Check::kCutShort;
  const unsigned char* r = Fetch(offset, kRecordHeaderBytes + payload_bytes);
  if (r == nullptr) return Check::kCutShort;
  std::uint32_t crc = Crc32c(0, r + 4, 16);
  crc = Crc32c(crc, r + kRecordHeaderBytes, payload_bytes);
  return crc == GetLe<std::uint32_t>(r + kRecordCrcOffset) ? Check::kValid : Check::kBadCrc;
}

std::uint64_t LogReader::FindNextValid(std::uint64_t from) {
  std::uint64_t q = from;
  while (q + kRecordHeaderBytes <= size_) {
    const std::size_t n =
        static_cast<std::size_t>(std::min<std::uint64_t>(kWindowBytes, size_ - q));
    const unsigned char* p = Fetch(q, n);
    if (p == nullptr) break;
    const void* hit = std::memchr(p, kSyncMarker[0], n);
    if (hit == nullptr) {
      q += n;
      continue;
    }
    const std::uint64_t candidate =
        q + static_cast<std::uint64_t>(static_cast<const unsigned char*>(hit) - p);
    std::uint32_t len = 0;
    if (Examine(candidate, len) == Check::kValid) return candidate;
    q = candidate + 1;
  }
  return size_;
}

bool LogReader::Next(LogRecord& record) {
  while (pos_ < size_) {
    std::uint32_t len = 0;
    const Check check = Examine(pos_, len);
    if (check == Check::kValid) {
      const unsigned char* r = Fetch(pos_, kRecordHeaderBytes + len);
      record.channel = GetLe<std::uint16_t>(r + 4);
      record.stamp_ns = GetLe<std::int64_t>(r + 8);
      record.offset = pos_;
      record.payload = std::string_view(reinterpret_cast<const char*>(r + kRecordHeaderBytes), len);
      pos_ += kRecordHeaderBytes + len;
      return true;
    }
    const std::uint64_t start = pos_;
    const std::uint64_t next = FindNextValid(start + 1);
    LogDamage d;
    d.offset = start;
    d.bytes = next - start;
    d.at_tail = next >= size_;
    switch (check) {
      case Check::kBadMarker:
        d.reason = "no sync marker where a record should start";
        break;
      case Check::kBadLength:
        d.reason = "record declares " + std::to_string(len) + " payload bytes (limit " +
                   std::to_string(kMaxPayloadBytes) + ")";
        break;
      case Check::kCutShort:
        d.reason = "record cut short: " + std::to_string(size_ - start) + " of " +
                   (len ? std::to_string(kRecordHeaderBytes + len) : std::string("at least 24")) +
                   " bytes present";
        break;
      case Check::kBadCrc:
        d.reason = "record CRC mismatch";
        break;
      case Check::kValid:
        break;
    }
    if (d.at_tail && check == Check::kCutShort) {
      d.reason += " (the writer stopped mid-record)";
    } else if (!d.at_tail) {
      d.reason += "; skipped to the next valid record";
    } else {
      d.reason += "; no valid record after it";
    }
    damage_.push_back(std::move(d));
    pos_ = next;
  }
  return false;
}

}  // namespace vtp::record
