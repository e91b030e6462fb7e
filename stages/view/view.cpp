#include "stages/view/view.h"

#include <chrono>
#include <set>
#include <stdexcept>
#include <thread>
#include <utility>

#include "pipeline/config_error.h"
#include "stages/view/view_streams.h"
#include "view/web_files.h"
#include "vtp/stats.pb.h"

namespace vtp {
namespace {

std::int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::int64_t UtcNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

constexpr std::int64_t kTimePeriodNs = 100'000'000;  // `time` messages, 10 Hz

}  // namespace

void ViewParams::Check(ParamCheck& c) const {
  c.Require(streams.size() == types.size(), "types", types.size(),
            "one type per stream (" + std::to_string(streams.size()) + " streams)");
  c.Require(topics.empty() || topics.size() == streams.size(), "topics", topics.size(),
            "empty, or one topic per stream");
  std::set<std::string> seen;
  for (std::size_t i = 0; i < streams.size(); ++i) {
    c.Require(!streams[i].empty() && seen.insert(streams[i]).second, "streams", streams[i],
              "names non-empty and unique");
    if (i < types.size()) {
      c.Require(view_internal::IsViewableType(types[i]), "types", types[i],
                "a type View shows: " + view_internal::ViewableTypeNames());
    }
  }
  c.Parses([this] {
    std::string address;
    std::uint16_t port = 0;
    try {
      view::ParseListenAddress(listen, address, port);
    } catch (const std::invalid_argument& e) {
      throw ConfigError("listen", e.what());
    }
  });
}

View::View(const Params& p) : p_(p), context_(std::make_unique<view_internal::ViewContext>()) {
  for (std::size_t i = 0; i < p_.streams.size(); ++i) {
    const std::string topic =
        p_.topics.empty() ? view_internal::TopicOf(p_.streams[i]) : p_.topics[i];
    auto stream = view_internal::MakeViewStream(*this, p_.streams[i], p_.types[i], topic, p_);
    if (stream == nullptr) throw ConfigError("types", "View cannot show " + p_.types[i]);
    streams_.push_back(std::move(stream));
  }
}

View::~View() {
  if (own_server_ && server_) server_->Stop();
}

void View::UseServer(std::shared_ptr<view::FoxgloveServer> server) {
  server_ = std::move(server);
  own_server_ = false;
}

void View::SetStatsSource(StatsSource source) { stats_source_ = std::move(source); }

void View::SetOnListening(std::function<void(const std::string& url)> on_listening) {
  on_listening_ = std::move(on_listening);
}

void View::SetMetadata(std::map<std::string, std::string> metadata) {
  metadata_ = std::move(metadata);
}

void View::Start() {
  if (own_server_) {
    view::ServerOptions options;
    try {
      view::ParseListenAddress(p_.listen, options.address, options.port);
    } catch (const std::invalid_argument& e) {
      throw ConfigError("listen", e.what());
    }
    options.metadata = metadata_;
    options.client_queue_bytes = static_cast<std::size_t>(p_.client_queue_bytes);
    options.files = view::BuiltinWebFiles();
    server_ = std::make_shared<view::FoxgloveServer>(std::move(options));
    try {
      server_->Start();
    } catch (const std::runtime_error& e) {
      throw ConfigError("listen", e.what());
    }
  }
  context_->server = server_.get();
  context_->params = &p_;
  const bool graph_time_is_real = dynamic_cast<const SimulatedClock*>(&clock()) == nullptr;
  context_->utc_offset_ns = graph_time_is_real ? UtcOffsetNs() : UtcNs() - NowNs();
  context_->header_offset_ns = UtcOffsetNs();
  for (auto& s : streams_) s->Advertise(*server_);
  if (stats_source_) {
    view::ChannelSpec spec = view_internal::ProtobufChannel("/vtp/stats", *v1::Stats::descriptor());
    stats_channel_ = server_->Advertise(spec);
  }
  if (on_listening_) on_listening_(server_->url());
  if (p_.wait_for_client_s > 0) {
    const std::int64_t until = SteadyNs() + static_cast<std::int64_t>(p_.wait_for_client_s * 1e9);
    while (!server_->HasFullSubscriber() && SteadyNs() < until) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
}

void View::Process() {
  // One message from each input that has one, so that no stream starves another.
  for (auto& s : streams_) s->Pump(*context_);
  PublishPeriodic();
}

void View::PublishPeriodic() {
  const std::int64_t now = SteadyNs();
  if (now >= next_periodic_steady_ns_) {
    next_periodic_steady_ns_ = now + kTimePeriodNs;
    server_->BroadcastTime(static_cast<std::uint64_t>(NowNs() + context_->utc_offset_ns));
  }
  if (stats_source_ && now >= next_stats_steady_ns_ && server_->HasSubscribers(stats_channel_)) {
    next_stats_steady_ns_ = now + static_cast<std::int64_t>(p_.stats_period_s * 1e9);
    v1::Stats stats;
    stats_source_(stats);
    stats.mutable_header()->set_stamp_ns(NowNs());
    stats.SerializeToString(&stats_bytes_);
    server_->Publish(stats_channel_, static_cast<std::uint64_t>(UtcNs()), stats_bytes_);
  }
}

void View::DrainClients(const view::FoxgloveServer& server, double timeout_s) {
  const std::int64_t until = SteadyNs() + static_cast<std::int64_t>(timeout_s * 1e9);
  while (SteadyNs() < until) {
    std::size_t queued = 0;
    for (const view::ClientStats& c : server.Clients()) queued += c.queued_bytes;
    if (queued == 0) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

void View::Stop() {
  if (!own_server_ || !server_) return;
  DrainClients(*server_, p_.drain_s);
  server_->Stop();
}

std::vector<Stage::NamedCount> View::ExtraCounters() const {
  const view::FoxgloveServer* server = server_.get();
  std::uint64_t clients = 0;
  if (server != nullptr) clients = server->Clients().size();
  return {{"clients", clients},
          {"connections", server ? server->total_connections() : 0},
          {"client_drops", server ? server->total_dropped() : 0},
          {"unshowable", context_->unshowable.Get()}};
}

}  // namespace vtp
