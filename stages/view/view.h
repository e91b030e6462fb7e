#pragma once
/// @file
/// View: the live view's stage. It serves chosen streams to Foxglove and to the built-in
/// page (view/web) through a FoxgloveServer (view/foxglove_server.h) on its own I/O
/// thread, and is normally made by the `view:` section of a graph file (view_section.h)
/// or `vtpipe run --view`.
///
/// Each stream "stage.port" is offered as the channel "/stage/port" carrying the
/// project's protobuf message (vtp.v1.*, schema = the FileDescriptorSet a .vtlog header
/// carries), and, for what a person looks at, as channels in Foxglove's own schemas
/// (view_streams.h): a tactile array as "<topic>/image" (foxglove.RawImage), its
/// contacts as "<topic>/annotations" (foxglove.ImageAnnotations), camera images as
/// "<topic>/image" (foxglove.CompressedImage, JPEG), marker corners and tracked patches
/// as annotations, poses as "<topic>/tf" (foxglove.FrameTransforms). With a stats
/// source (SetStatsSource) it also offers "/vtp/stats" (vtp.v1.Stats).
///
/// The graph never waits for a client: View runs in a group of its own, its inputs drop
/// the oldest message when full, a message is encoded only when some client subscribes
/// to its channel (and the channel's rate limit lets it through), and Publish only
/// appends to each client's bounded queue (drops counted per client and channel).
/// Log times are the message's stamp_ns mapped to UTC (ns since the Unix epoch): in a
/// real-time run by the graph's own UTC offset (the one DDS and .vtlog stamps carry,
/// Clock::utc_offset_ns), under simulated or replayed time by the offset between that
/// time and UTC at Start, so a viewer's timeline shows the present. The header inside
/// each protobuf message is the one DDS and recordings carry.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "pipeline/params.h"
#include "pipeline/stage.h"
#include "view/foxglove_server.h"

namespace vtp {
namespace v1 {
class Stats;
}  // namespace v1

struct ViewParams {
  std::string listen = "127.0.0.1:8765";
  std::vector<std::string> streams;
  std::vector<std::string> types;
  std::vector<std::string> topics;
  double max_rate_hz = 30;
  double message_rate_hz = 0;
  std::int64_t client_queue_bytes = 16 << 20;
  double wait_for_client_s = 0;
  std::int64_t jpeg_quality = 80;
  double tactile_full_scale = 0;
  std::int64_t tactile_upscale = 8;
  double stats_period_s = 1;
  double drain_s = 2;

  template <class V>
  void Visit(V& v) {
    v("listen", listen,
      "[address:]port to serve on; a bare port binds loopback (127.0.0.1), another "
      "address only when named; port 0 picks a free one")
        .NotEmpty();
    v("streams", streams, "what to offer, each \"stage.port\"; each is an input port");
    v("types", types, "the in-process type of each stream (e.g. ContactSet), same order");
    v("topics", topics,
      "the channel topic of each stream, same order; empty: \"/stage/port\" of the stream");
    v("max_rate_hz", max_rate_hz,
      "most messages per second on each image channel (tactile and camera images and "
      "their annotations); 0: no limit")
        .NonNegative();
    v("message_rate_hz", message_rate_hz,
      "most messages per second on every other channel; 0: no limit")
        .NonNegative();
    v("client_queue_bytes", client_queue_bytes,
      "payload bytes each client's send queue holds; a message that does not fit is "
      "dropped for that client and counted")
        .InRange(4096, std::int64_t{1} << 32);
    v("wait_for_client_s", wait_for_client_s,
      "Start waits up to this long for a client that subscribes to every channel, so "
      "that it sees the run from the first message; 0: do not wait")
        .InRange(0, 3600);
    v("jpeg_quality", jpeg_quality, "JPEG quality of camera images, 1..100").InRange(1, 100);
    v("tactile_full_scale", tactile_full_scale,
      "value at the top of the tactile images' colour map (Pa when calibrated, counts "
      "when raw); 0: the largest value seen so far on that array")
        .NonNegative();
    v("tactile_upscale", tactile_upscale, "pixels per taxel side in the tactile images")
        .InRange(1, 64);
    v("stats_period_s", stats_period_s, "seconds between two /vtp/stats messages")
        .InRange(0.05, 3600);
    v("drain_s", drain_s,
      "at the end of the run, seconds to wait for the clients to take what is queued "
      "for them before the server closes")
        .InRange(0, 600);
  }
  /// streams and types: one type per stream, names unique, every type one View shows.
  void Check(ParamCheck& c) const;
};

namespace view_internal {
class ViewStream;
struct ViewContext;
}  // namespace view_internal

class View final : public StageOf<View> {
 public:
  using Params = ViewParams;
  using StatsSource = std::function<void(v1::Stats& out)>;
  static constexpr std::string_view kKind = "View";
  static constexpr bool kDynamicPorts = true;
  static constexpr std::string_view kDoc =
      "serves streams live over the Foxglove WebSocket protocol and the built-in page "
      "(GET /), on its own I/O thread; slow clients drop, the graph never waits";

  explicit View(const Params& p);
  ~View() override;
  void Start() override;
  void Process() override;
  void Stop() override;
  std::vector<NamedCount> ExtraCounters() const override;

  /// Serve through `server` (already started, shared with other runs: `vtpipe view
  /// --loop`) instead of one of its own; `listen` is then unused. Before Start.
  void UseServer(std::shared_ptr<view::FoxgloveServer> server);
  /// Offer "/vtp/stats", filled by `source` every stats_period_s. Before Start.
  void SetStatsSource(StatsSource source);
  /// Called by Start with the server's URL ("ws://127.0.0.1:8765") once it listens and
  /// before Start waits for a client (wait_for_client_s), so that the user (or a test)
  /// learns where to connect. Before Start.
  void SetOnListening(std::function<void(const std::string& url)> on_listening);
  /// serverInfo metadata (graph name, clock). Before Start.
  void SetMetadata(std::map<std::string, std::string> metadata);
  /// Waits up to `timeout_s` until no client of `server` has anything queued, so that a
  /// client that keeps up sees a run to its last message before the server closes.
  static void DrainClients(const view::FoxgloveServer& server, double timeout_s);
  /// The server (after Start): its URL, clients and drops.
  const view::FoxgloveServer* server() const { return server_.get(); }

 private:
  void PublishPeriodic();

  Params p_;
  std::vector<std::unique_ptr<view_internal::ViewStream>> streams_;
  std::unique_ptr<view_internal::ViewContext> context_;
  std::shared_ptr<view::FoxgloveServer> server_;
  bool own_server_ = true;
  std::map<std::string, std::string> metadata_;
  StatsSource stats_source_;
  std::function<void(const std::string&)> on_listening_;
  view::ChannelId stats_channel_ = 0;
  std::int64_t next_periodic_steady_ns_ = 0;
  std::int64_t next_stats_steady_ns_ = 0;
  std::string stats_bytes_;
};

}  // namespace vtp
