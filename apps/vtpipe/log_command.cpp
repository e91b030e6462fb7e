// `vtpipe log info|dump`: reads a .vtlog with LogReader and decodes payloads with the
// file's own FileDescriptorSet (SchemaPool), so it needs no compiled-in schemas.
#include "apps/vtpipe/log_command.h"

#include <cstdio>
#include <ctime>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "apps/vtpipe/commands.h"
#include "apps/vtpipe/json_output.h"
#include "record/log_reader.h"
#include "record/schema_set.h"

namespace vtp::cli {

namespace {

struct LogArgs {
  std::string file;
  std::string stream;
  bool json = false;
};

std::string Seconds(std::int64_t ns) {
  char b[48];
  std::snprintf(b, sizeof b, "%.9f s", static_cast<double>(ns) * 1e-9);
  return b;
}

/// "UTC from 2026-12-23T22:40:01.123456789Z" for stamps of a real-time run (after
/// 2000-01-01), else "graph time (a simulated or replayed run)": docs/runtime.md "Time".
std::string ClockOf(std::int64_t first_ns) {
  constexpr std::int64_t kYear2000Ns = 946'684'800'000'000'000;
  if (first_ns < kYear2000Ns) return "graph time (a simulated or replayed run)";
  const std::time_t seconds = static_cast<std::time_t>(first_ns / 1'000'000'000);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char b[64];
  const std::size_t n = std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%S", &utc);
  std::snprintf(b + n, sizeof b - n, ".%09lldZ", static_cast<long long>(first_ns % 1'000'000'000));
  return std::string("UTC from ") + b;
}

void PrintDamage(std::ostream& out, const std::vector<record::LogDamage>& damage) {
  for (const record::LogDamage& d : damage) {
    out << "  offset " << d.offset << ": " << d.bytes << " bytes" << (d.at_tail ? " (tail)" : "")
        << ": " << d.reason << "\n";
  }
}

std::unique_ptr<record::SchemaPool> PoolOf(const record::LogReader& reader, std::string& error) {
  try {
    return std::make_unique<record::SchemaPool>(reader.header().descriptor_set);
  } catch (const std::exception& e) {
    error = e.what();
    return nullptr;
  }
}

int Info(const LogArgs& args) {
  std::unique_ptr<record::LogReader> reader;
  try {
    reader = record::LogReader::Open(args.file);
  } catch (const record::LogError& e) {
    std::cerr << "vtpipe log info: " << e.what() << "\n";
    return kExitBadConfig;
  }
  struct Totals {
    std::uint64_t records = 0, bytes = 0;
    std::int64_t first = 0, last = 0;
  };
  std::map<std::uint16_t, Totals> per_channel;
  std::optional<std::int64_t> first, last;
  record::LogRecord rec;
  std::uint64_t unknown = 0;
  while (reader->Next(rec)) {
    if (reader->header().FindChannel(rec.channel) == nullptr) ++unknown;
    Totals& t = per_channel[rec.channel];
    if (t.records == 0) t.first = rec.stamp_ns;
    ++t.records;
    t.bytes += rec.payload.size();
    t.last = rec.stamp_ns;
    if (!first || rec.stamp_ns < *first) first = rec.stamp_ns;
    if (!last || rec.stamp_ns > *last) last = rec.stamp_ns;
  }
  const record::LogHeader& h = reader->header();
  std::cout << "file      " << args.file << " (" << reader->file_bytes()
            << " bytes, format version " << h.version << ")\n";
  if (first) {
    std::cout << "duration  " << Seconds(*last - *first) << " (stamps " << *first << " .. " << *last
              << " ns)\n";
    std::cout << "clock     " << ClockOf(*first) << "\n";
  } else {
    std::cout << "duration  0 (no records)\n";
  }
  std::cout << "streams   " << h.channels.size() << "\n";
  char line[512];
  std::snprintf(line, sizeof line, "  %-5s %-32s %-26s %10s %12s %10s\n", "id", "stream", "type",
                "records", "bytes", "rate_hz");
  std::cout << line;
  for (const record::ChannelInfo& c : h.channels) {
    const Totals t = per_channel.count(c.id) ? per_channel[c.id] : Totals{};
    const double span_s = static_cast<double>(t.last - t.first) * 1e-9;
    const double rate =
        t.records > 1 && span_s > 0 ? static_cast<double>(t.records - 1) / span_s : 0;
    std::snprintf(line, sizeof line, "  %-5u %-32s %-26s %10llu %12llu %10.1f\n", c.id,
                  c.stream.c_str(), c.type.c_str(), static_cast<unsigned long long>(t.records),
                  static_cast<unsigned long long>(t.bytes), rate);
    std::cout << line;
  }
  if (unknown) std::cout << "  (" << unknown << " records on channels not in the header)\n";
  std::string error;
  const auto pool = PoolOf(*reader, error);
  std::cout << "schemas   ";
  if (pool == nullptr) {
    std::cout << "unreadable: " << error << "\n";
  } else {
    for (std::size_t i = 0; i < pool->files().size(); ++i) {
      std::cout << (i ? ", " : "") << pool->files()[i];
    }
    std::cout << (pool->files().empty() ? "none\n" : "\n");
    for (const record::ChannelInfo& c : h.channels) {
      if (pool->Find(c.type) == nullptr) {
        std::cout << "  missing: " << c.type << " (stream " << c.stream << ")\n";
      }
    }
  }
  const auto& damage = reader->damage();
  if (damage.empty()) {
    std::cout << "damage    none\n";
  } else {
    std::uint64_t bytes = 0;
    for (const auto& d : damage) bytes += d.bytes;
    std::cout << "damage    " << damage.size() << " span" << (damage.size() == 1 ? "" : "s") << ", "
              << bytes << " bytes skipped\n";
    PrintDamage(std::cout, damage);
  }
  return kExitOk;
}

int Dump(const LogArgs& args) {
  std::unique_ptr<record::LogReader> reader;
  try {
    reader = record::LogReader::Open(args.file);
  } catch (const record::LogError& e) {
    std::cerr << "vtpipe log dump: " << e.what() << "\n";
    return kExitBadConfig;
  }
  const record::LogHeader& h = reader->header();
  std::optional<std::uint16_t> only;
  if (!args.stream.empty()) {
    std::string names;
    for (const auto& c : h.channels) {
      if (c.stream == args.stream) only = c.id;
      names += (names.empty() ? "" : ", ") + c.stream;
    }
    if (!only) {
      std::cerr << "vtpipe log dump: " << args.file << " has no stream '" << args.stream
                << "' (streams: " << (names.empty() ? "none" : names) << ")\n";
      return kExitBadConfig;
    }
  }
  std::string error;
  const auto pool = PoolOf(*reader, error);
  if (pool == nullptr) std::cerr << "vtpipe log dump: schemas unreadable: " << error << "\n";
  record::LogRecord rec;
  std::string json;
  std::uint64_t undecodable = 0;
  while (reader->Next(rec)) {
    if (only && rec.channel != *only) continue;
    const record::ChannelInfo* c = h.FindChannel(rec.channel);
    const std::string stream = c ? c->stream : "channel " + std::to_string(rec.channel);
    const google::protobuf::Descriptor* type = c && pool ? pool->Find(c->type) : nullptr;
    std::string message_error = type ? "" : "no schema for " + (c ? c->type : std::string("?"));
    std::unique_ptr<google::protobuf::Message> m;
    bool decoded = false;
    if (args.json) {
      decoded = type && pool->ToJson(*type, rec.payload, json, message_error);
    } else if (type) {
      m = pool->Parse(*type, rec.payload);
      decoded = m != nullptr;
      if (!decoded) message_error = "payload does not parse as " + type->full_name();
    }
    if (!decoded) ++undecodable;
    if (args.json) {
      // The message is protobuf's JSON (the file's own schema), parsed so that the line
      // is one document written by one serializer.
      Json message = decoded ? Json::parse(json, nullptr, false) : Json(nullptr);
      if (message.is_discarded()) {
        message = nullptr;
        message_error = "protobuf JSON of " + c->type + " does not parse";
        decoded = false;
        ++undecodable;
      }
      Json line = {{"offset", rec.offset},        {"stream", stream},
                   {"type", c ? c->type : ""},    {"stamp_ns", rec.stamp_ns},
                   {"bytes", rec.payload.size()}, {"message", std::move(message)}};
      if (!decoded) line["error"] = message_error;
      PrintJsonLine(std::cout, line);
    } else {
      std::cout << Seconds(rec.stamp_ns) << "  " << stream << "  " << rec.payload.size()
                << " bytes  " << (decoded ? m->ShortDebugString() : "(" + message_error + ")")
                << "\n";
    }
  }
  if (!reader->damage().empty()) {
    std::cerr << "vtpipe log dump: " << reader->damage().size() << " damaged span"
              << (reader->damage().size() == 1 ? "" : "s") << " skipped:\n";
    PrintDamage(std::cerr, reader->damage());
  }
  if (undecodable) std::cerr << "vtpipe log dump: " << undecodable << " records undecodable\n";
  return kExitOk;
}

}  // namespace

void RegisterLogCommand(CLI::App& app, CommandList& commands) {
  auto args = std::make_shared<LogArgs>();
  CLI::App* log = app.add_subcommand("log", "inspect a .vtlog recording");
  log->require_subcommand(1);
  CLI::App* info = log->add_subcommand("info", "streams, counts, duration, schemas, damage");
  info->add_option("file", args->file, "the .vtlog file")->required();
  CLI::App* dump = log->add_subcommand("dump", "every record, decoded with the file's schemas");
  dump->add_option("file", args->file, "the .vtlog file")->required();
  dump->add_option("--stream", args->stream, "only this stream (\"stage.port\")");
  dump->add_flag("--json", args->json, "one JSON object per line (protobuf JSON)");
  commands.emplace_back(info, [args] { return Info(*args); });
  commands.emplace_back(dump, [args] { return Dump(*args); });
}

}  // namespace vtp::cli
