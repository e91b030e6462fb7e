#pragma once
/// @file
/// Replay: a source that plays streams back from a .vtlog file (docs/vtlog.md).
///
/// Ports are made in the constructor from the parameters (the file is opened only in
/// Start): one output per entry of `streams`, named by the stream string and typed by
/// the matching entry of `types`. Start checks that the file records each stream with
/// that type's protobuf message (ConfigError listing what the file has otherwise).
/// Each record is emitted with its recorded origin_ns, so latencies and anything
/// derived from origin times come out as in the recorded run.
///
/// Pacing: record k is due at start + (stamp_k − stamp_0) / speed, start being the graph
/// time when the graph starts; `speed: 0` plays as fast as the graph takes it. Under
/// `clock: replay` the graph clock is the recording's: it starts at the first recorded
/// stamp and jumps to each record's stamp (speed is ignored). Other streams in the file
/// are skipped. Damaged records are skipped and counted (bad_inputs, and the counters
/// damaged_spans, damaged_bytes). At the end of the file the source finishes.
///
///   replay:
///     kind: Replay
///     params: {path: run.vtlog, streams: [left_array.frames], types: [TactileFrame],
///              speed: 1}
///   connections:
///     - {from: replay.left_array.frames, to: left_calib.raw}

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "pipeline/metrics.h"
#include "pipeline/params.h"
#include "pipeline/stage.h"
#include "record/log_reader.h"
#include "wire/wire_type.h"

namespace vtp {

struct ReplayParams {
  std::string path;
  std::vector<std::string> streams;
  std::vector<std::string> types;
  double speed = 1.0;

  template <class V>
  void Visit(V& v) {
    v("path", path, "the .vtlog file to play; must be set");
    v("streams", streams, "streams to play, each \"stage.port\" as recorded; each is an output");
    v("types", types, "the in-process type of each stream (e.g. TactileFrame), same order");
    v("speed", speed, "playback rate relative to the recording; 0: as fast as possible")
        .NonNegative();
  }
  /// streams and types: io::RequireStreamTypes.
  void Check(ParamCheck& c) const;
};

class Replay final : public StageOf<Replay> {
 public:
  using Params = ReplayParams;
  static constexpr std::string_view kKind = "Replay";
  static constexpr bool kDynamicPorts = true;
  static constexpr std::string_view kDoc =
      "plays streams back from a .vtlog file, paced by the recorded timestamps (speed "
      "factor) or as fast as possible";

  explicit Replay(const Params& p);
  std::int64_t period_ns() const override { return 0; }
  std::int64_t NextDeadlineNs() const override;
  void Start() override;
  void Process() override;
  std::vector<NamedCount> ExtraCounters() const override;

  std::uint64_t records_played() const { return played_.Get(); }

 private:
  struct Stream {
    const io::WireType* type = nullptr;
    std::unique_ptr<OutputPortBase> output;
  };
  /// Reads up to the next record of a played stream; false at the end of the file.
  bool Advance();
  void NoteDamage();

  Params p_;
  std::vector<Stream> streams_;
  std::unique_ptr<record::LogReader> reader_;
  std::vector<int> stream_of_channel_;  // channel id → index in streams_, or -1
  record::LogRecord next_;
  bool has_next_ = false;
  bool recorded_time_ = false;  // clock: replay
  std::int64_t first_stamp_ns_ = 0;
  std::int64_t start_ns_ = 0;
  std::int64_t deadline_ns_ = -1;
  std::size_t damage_seen_ = 0;
  Counter played_;
  Counter skipped_;
  Counter damaged_spans_;
  Counter damaged_bytes_;
};

}  // namespace vtp
