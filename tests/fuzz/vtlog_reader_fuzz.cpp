// libFuzzer target for LogReader: any bytes must give either a LogError (bad header) or
// a sequence of records and damage reports — no crash, no hang, no huge allocation —
// and the reported spans must tile the file after the header exactly.

#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "record/log_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  std::unique_ptr<vtp::record::LogReader> reader;
  try {
    reader = vtp::record::LogReader::FromBytes("fuzz", bytes);
  } catch (const vtp::record::LogError&) {
    return 0;
  }
  vtp::record::LogRecord record;
  std::uint64_t covered = reader->header().bytes;
  std::size_t damage_seen = 0;
  auto account_damage = [&] {
    for (; damage_seen < reader->damage().size(); ++damage_seen) {
      const auto& d = reader->damage()[damage_seen];
      if (d.offset != covered || d.bytes == 0) std::abort();
      covered += d.bytes;
    }
  };
  while (reader->Next(record)) {
    account_damage();
    if (record.offset != covered) std::abort();
    covered += vtp::record::kRecordHeaderBytes + record.payload.size();
  }
  account_damage();
  if (covered != size) std::abort();
  return 0;
}
