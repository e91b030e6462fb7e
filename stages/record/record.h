#pragma once
/// @file
/// Record: writes chosen streams to a .vtlog file (docs/vtlog.md), each message as one
/// record stamped with its stamp_ns (when its producer emitted it, graph clock).
///
/// The graph thread only serializes: Process reads a message, turns it into protobuf
/// bytes (WireType::ReadSerialized) and copies them into a preallocated byte ring. The
/// stage's own writer thread drains the ring into the file, so no file I/O runs on the
/// graph thread. When the ring is full, `policy: block` (lossless) makes Process wait
/// for the writer and counts the waits and the time spent (`stalls`, `stall_ns`: the
/// disk is too slow for the stream); `policy: drop` drops the record and counts it
/// (`dropped`). A message larger than the whole ring is dropped under either policy.
/// A write error (disk full) fails the stage at its next Process or at Stop.
///
/// Ports: one input per stream, named by the stream string ("stage.port") and typed by
/// the matching entry of `types` (an in-process payload name with a wire type).
/// Counters (stats table and JSON): records, bytes, dropped, stalls, stall_ns,
/// write_errors (0 or 1), lost.
///
///   record:
///     kind: Record
///     params: {path: run.vtlog, streams: [left_array.frames, left_slip.contacts],
///              types: [TactileFrame, ContactSet], policy: block}
///   connections:
///     - {from: left_array.frames, to: record.left_array.frames, overflow: block}

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "pipeline/metrics.h"
#include "pipeline/params.h"
#include "pipeline/stage.h"
#include "record/byte_ring.h"
#include "record/log_writer.h"
#include "wire/wire_type.h"

namespace vtp {

struct RecordParams {
  std::string path;
  std::vector<std::string> streams;
  std::vector<std::string> types;
  std::string policy = "block";
  std::int64_t ring_bytes = 8 << 20;
  std::string fsync = "close";
  std::string frame_id;
  std::string on_write_error = "stop_graph";

  template <class V>
  void Visit(V& v) {
    v("path", path, "the .vtlog file to write (created or truncated); must be set");
    v("streams", streams, "what to record, each \"stage.port\"; each is an input port");
    v("types", types, "the in-process type of each stream (e.g. ContactSet), same order");
    v("policy", policy, "ring full: block (lossless; waits are counted as stalls) or drop")
        .OneOf({"block", "drop"});
    v("ring_bytes", ring_bytes, "bytes between the graph thread and the writer thread")
        .InRange(4096, std::int64_t{1} << 32);
    v("fsync", fsync,
      "close (fdatasync once at the end), flush (whenever the ring runs dry) "
      "or never")
        .OneOf({"close", "flush", "never"});
    v("frame_id", frame_id, "frame_id written into each record's header");
    v("on_write_error", on_write_error,
      "the file cannot be written (disk full): stop_graph (fail with the error) or "
      "stop_recording (report it, count what follows as lost, the graph goes on)")
        .OneOf({"stop_graph", "stop_recording"});
  }
  /// streams and types: io::RequireStreamTypes; at most 65535 streams.
  void Check(ParamCheck& c) const;
};

class Record final : public StageOf<Record> {
 public:
  using Params = RecordParams;
  static constexpr std::string_view kKind = "Record";
  static constexpr bool kDynamicPorts = true;
  static constexpr std::string_view kDoc =
      "writes streams to a .vtlog file on its own writer thread; block (lossless, stalls "
      "counted) or drop when the disk falls behind";

  explicit Record(const Params& p);
  ~Record() override;
  void Start() override;
  void Process() override;
  void Stop() override;
  std::vector<NamedCount> ExtraCounters() const override;

  std::uint64_t records_written() const { return written_.Get(); }
  std::uint64_t bytes_written() const { return bytes_.Get(); }
  std::uint64_t dropped() const { return dropped_.Get(); }
  std::uint64_t stalls() const { return stalls_.Get(); }
  std::uint64_t stall_ns() const { return stall_ns_.Get(); }
  /// 1 once writing failed (write_error() says how), else 0.
  std::uint64_t write_errors() const { return writer_failed_.load() ? 1 : 0; }
  /// Messages read after writing failed, and records the writer thread discarded then.
  std::uint64_t lost() const { return lost_.Get() + lost_in_writer_.Get(); }
  /// The failure: file, stream, records before it and the system's reason; "" if none.
  std::string write_error() const;

 private:
  struct Stream {
    const io::WireType* type = nullptr;
    std::unique_ptr<InputPortBase> input;
  };
  void Enqueue(std::uint16_t channel, const io::WireEnvelope& envelope);
  void WriterLoop();
  void DiscardAfterFailure();
  void FailWriting(const std::string& message);
  void ThrowIfWriterFailed();
  void DiscardInputs();
  bool stop_graph() const { return p_.on_write_error == "stop_graph"; }

  Params p_;
  std::vector<Stream> streams_;
  std::string bytes_scratch_;
  std::unique_ptr<record::ByteRing> ring_;
  std::unique_ptr<record::LogWriter> writer_;
  std::thread thread_;
  std::atomic<bool> writer_failed_{false};
  std::string writer_error_;  // set before writer_failed_ is released
  // Graph thread.
  Counter dropped_;
  Counter stalls_;
  Counter stall_ns_;
  Counter lost_;
  // Writer thread.
  Counter written_;
  Counter bytes_;
  Counter lost_in_writer_;
};

}  // namespace vtp
