#include "view/server_core.h"

#include <algorithm>
#include <chrono>
#include <random>
#include <stdexcept>
#include <utility>
#include <variant>

namespace vtp::view {
namespace {

std::string NewSessionId() {
  const auto now = std::chrono::system_clock::now().time_since_epoch();
  std::random_device random;
  return std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(now).count()) + "-" +
         std::to_string(random());
}

std::shared_ptr<const std::string> Shared(std::string text) {
  return std::make_shared<const std::string>(std::move(text));
}

}  // namespace

SubscriberCounts::~SubscriberCounts() {
  for (auto& chunk : chunks_) delete[] chunk.load();
}

std::atomic<std::uint32_t>& SubscriberCounts::At(ChannelId id) {
  auto& slot = chunks_[id / kChunk];
  std::atomic<std::uint32_t>* chunk = slot.load(std::memory_order_acquire);
  if (chunk == nullptr) {
    chunk = new std::atomic<std::uint32_t>[kChunk]();
    slot.store(chunk, std::memory_order_release);
  }
  return chunk[id % kChunk];
}

std::uint32_t SubscriberCounts::Load(ChannelId id) const {
  if (id >= kMaxChannels) return 0;
  const std::atomic<std::uint32_t>* chunk = chunks_[id / kChunk].load(std::memory_order_acquire);
  return chunk == nullptr ? 0 : chunk[id % kChunk].load(std::memory_order_relaxed);
}

ServerCore::ServerCore(const ServerOptions& options)
    : options_(options), session_id_(NewSessionId()) {}

void ServerCore::QueueControl(ClientState& client, std::shared_ptr<const std::string> text,
                              Wakes& wakes) {
  if (client.closed) return;
  OutMessage message;
  message.body = std::move(text);
  message.text = true;
  client.queue.push_back(std::move(message));
  if (!client.writing) {
    client.writing = true;
    wakes.push_back(client.shared_from_this());
  }
}

void ServerCore::Wake(const Wakes& wakes) {
  for (const auto& client : wakes) client->wake();
}

void ServerCore::BroadcastControl(std::shared_ptr<const std::string> text) {
  Wakes wakes;
  {
    std::lock_guard lock(mutex_);
    for (const auto& client : clients_) QueueControl(*client, text, wakes);
  }
  Wake(wakes);
}

ChannelId ServerCore::Advertise(const ChannelSpec& spec) {
  ChannelId id = 0;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [existing, channel] : channels_) {
      if (channel.spec.topic == spec.topic && channel.spec.schema_name == spec.schema_name) {
        return existing;
      }
    }
    if (next_channel_ >= SubscriberCounts::kMaxChannels) {
      throw std::length_error("FoxgloveServer: more than " +
                              std::to_string(SubscriberCounts::kMaxChannels - 1) +
                              " channels advertised");
    }
    id = next_channel_++;
    counts_.At(id);  // allocated here, so HasSubscribers never allocates
    channels_[id].spec = spec;
  }
  BroadcastControl(Shared(protocol::Advertise({{id, &spec}})));
  return id;
}

void ServerCore::EndSubscriptionLocked(ClientState& client, std::uint32_t subscription,
                                       ChannelId channel) {
  client.subscriptions.erase(subscription);
  const auto it = channels_.find(channel);
  if (it == channels_.end()) return;
  auto& subs = it->second.subscribers;
  const auto gone = std::remove_if(subs.begin(), subs.end(), [&](const Subscriber& s) {
    return s.client == &client && s.subscription == subscription;
  });
  const auto removed = static_cast<std::uint32_t>(subs.end() - gone);
  subs.erase(gone, subs.end());
  counts_.At(channel).fetch_sub(removed, std::memory_order_relaxed);
}

void ServerCore::Unadvertise(ChannelId channel) {
  {
    std::lock_guard lock(mutex_);
    const auto it = channels_.find(channel);
    if (it == channels_.end()) return;
    for (const Subscriber& s : it->second.subscribers)
      s.client->subscriptions.erase(s.subscription);
    counts_.At(channel).store(0, std::memory_order_relaxed);
    channels_.erase(it);
  }
  BroadcastControl(Shared(protocol::Unadvertise({channel})));
}

bool ServerCore::HasFullSubscriber() const {
  std::lock_guard lock(mutex_);
  for (const auto& client : clients_) {
    bool all = true;
    for (const auto& [id, channel] : channels_) {
      const bool has = std::any_of(channel.subscribers.begin(), channel.subscribers.end(),
                                   [&](const Subscriber& s) { return s.client == client.get(); });
      if (!has) {
        all = false;
        break;
      }
    }
    if (all) return true;
  }
  return false;
}

void ServerCore::Publish(ChannelId channel, std::uint64_t log_time_ns, std::string_view payload) {
  if (!HasSubscribers(channel)) return;
  // The one copy, outside the lock; every subscriber's queue references it.
  auto body = std::make_shared<const std::string>(payload);
  Wakes wakes;
  {
    std::lock_guard lock(mutex_);
    const auto it = channels_.find(channel);
    if (it == channels_.end()) return;
    for (const Subscriber& s : it->second.subscribers) {
      ClientState& client = *s.client;
      if (client.closed) continue;
      if (client.queued_bytes + body->size() > options_.client_queue_bytes) {
        ++client.dropped;
        ++total_dropped_;
        ChannelDrops& drops = client.drops[channel];
        if (drops.topic.empty()) drops.topic = it->second.spec.topic;
        ++drops.dropped;
        continue;
      }
      OutMessage message;
      message.body = body;
      message.data = true;
      message.channel = channel;
      message.header_size = protocol::kDataHeaderBytes;
      protocol::MessageDataHeader(s.subscription, log_time_ns, message.header.data());
      client.queue.push_back(std::move(message));
      client.queued_bytes += body->size();
      if (!client.writing) {
        client.writing = true;
        wakes.push_back(client.shared_from_this());
      }
    }
  }
  Wake(wakes);
}

void ServerCore::BroadcastTime(std::uint64_t time_ns) {
  Wakes wakes;
  {
    std::lock_guard lock(mutex_);
    for (const auto& client : clients_) {
      if (client->closed) continue;
      // A time not yet sent is superseded, so a stalled client holds at most one.
      if (!client->queue.empty() && !client->queue.back().text && !client->queue.back().data) {
        protocol::TimeMessage(time_ns, client->queue.back().header.data());
        continue;
      }
      OutMessage message;
      message.header_size = protocol::kTimeBytes;
      protocol::TimeMessage(time_ns, message.header.data());
      client->queue.push_back(std::move(message));
      if (!client->writing) {
        client->writing = true;
        wakes.push_back(client);
      }
    }
  }
  Wake(wakes);
}

void ServerCore::BroadcastStatus(int level, const std::string& message) {
  BroadcastControl(Shared(protocol::Status(level, message)));
}

std::vector<ClientStats> ServerCore::Clients() const {
  std::lock_guard lock(mutex_);
  std::vector<ClientStats> stats;
  stats.reserve(clients_.size());
  for (const auto& client : clients_) {
    ClientStats s;
    s.remote = client->remote;
    s.messages_sent = client->messages_sent;
    s.bytes_sent = client->bytes_sent;
    s.dropped = client->dropped;
    s.queued_bytes = client->queued_bytes;
    s.subscriptions = client->subscriptions.size();
    for (const auto& [id, drops] : client->drops) s.drops.push_back(drops);
    stats.push_back(std::move(s));
  }
  return stats;
}

std::uint64_t ServerCore::total_dropped() const {
  std::lock_guard lock(mutex_);
  return total_dropped_;
}

std::uint64_t ServerCore::total_connections() const {
  std::lock_guard lock(mutex_);
  return total_connections_;
}

bool ServerCore::HasRoom() const {
  std::lock_guard lock(mutex_);
  return running_ && clients_.size() < options_.max_clients;
}

std::shared_ptr<ClientState> ServerCore::AddClient(std::string remote, std::function<void()> wake) {
  auto client = std::make_shared<ClientState>();
  client->remote = std::move(remote);
  client->wake = std::move(wake);
  std::lock_guard lock(mutex_);
  client->closed = !running_;
  std::vector<std::pair<ChannelId, const ChannelSpec*>> channels;
  for (const auto& [id, channel] : channels_) channels.emplace_back(id, &channel.spec);
  Wakes unused;  // the writer is held (writing) until the handshake is done
  QueueControl(*client, Shared(protocol::ServerInfo(options_.name, options_.metadata, session_id_)),
               unused);
  QueueControl(*client, Shared(protocol::Advertise(channels)), unused);
  clients_.push_back(client);
  ++total_connections_;
  return client;
}

void ServerCore::RemoveClient(const std::shared_ptr<ClientState>& client) {
  std::lock_guard lock(mutex_);
  const auto it = std::find(clients_.begin(), clients_.end(), client);
  if (it == clients_.end()) return;
  while (!client->subscriptions.empty()) {
    const auto [subscription, channel] = *client->subscriptions.begin();
    EndSubscriptionLocked(*client, subscription, channel);
  }
  client->closed = true;
  client->queue.clear();
  client->queued_bytes = 0;
  clients_.erase(it);
}

void ServerCore::HandleText(ClientState& client, std::string_view text) {
  auto parsed = protocol::ParseClientText(text);
  std::vector<std::string> errors;
  if (auto* error = std::get_if<std::string>(&parsed)) {
    errors.push_back(std::move(*error));
  }
  Wakes wakes;
  std::lock_guard lock(mutex_);
  if (auto* request = std::get_if<protocol::ClientRequest>(&parsed)) {
    if (request->op == protocol::ClientRequest::Op::kSubscribe) {
      for (const auto& s : request->subscriptions) {
        const auto channel = channels_.find(s.channel);
        if (client.subscriptions.count(s.id) > 0) {
          errors.push_back("subscribe: subscription id " + std::to_string(s.id) +
                           " is already in use");
        } else if (channel == channels_.end()) {
          errors.push_back("subscribe: unknown channel id " + std::to_string(s.channel));
        } else {
          client.subscriptions[s.id] = s.channel;
          channel->second.subscribers.push_back({&client, s.id});
          counts_.At(s.channel).fetch_add(1, std::memory_order_relaxed);
        }
      }
    } else {
      for (const std::uint32_t id : request->subscription_ids) {
        const auto it = client.subscriptions.find(id);
        if (it == client.subscriptions.end()) {
          errors.push_back("unsubscribe: unknown subscription id " + std::to_string(id));
        } else {
          EndSubscriptionLocked(client, id, it->second);
        }
      }
    }
  }
  for (const auto& error : errors) QueueControl(client, Shared(protocol::Status(2, error)), wakes);
  // Wakes run on this (the I/O) thread's queue; posting under the lock is harmless here.
  Wake(wakes);
}

void ServerCore::HandleBinary(ClientState& client) {
  Wakes wakes;
  {
    std::lock_guard lock(mutex_);
    QueueControl(client,
                 Shared(protocol::Status(2,
                                         "binary messages are not accepted: this server does "
                                         "not offer the clientPublish capability")),
                 wakes);
  }
  Wake(wakes);
}

bool ServerCore::NextToSend(ClientState& client, OutMessage& out) {
  std::lock_guard lock(mutex_);
  if (client.closed || client.queue.empty()) {
    client.writing = false;
    return false;
  }
  out = std::move(client.queue.front());
  client.queue.pop_front();
  return true;
}

void ServerCore::Sent(ClientState& client, const OutMessage& message) {
  std::lock_guard lock(mutex_);
  if (!message.data || client.closed) return;
  client.queued_bytes -= message.payload_bytes();
  ++client.messages_sent;
  client.bytes_sent += message.payload_bytes();
}

void ServerCore::Shutdown() {
  std::lock_guard lock(mutex_);
  running_ = false;
  for (const auto& client : clients_) {
    client->closed = true;
    client->queue.clear();
    client->queued_bytes = 0;
    client->subscriptions.clear();
  }
  for (auto& [id, channel] : channels_) {
    channel.subscribers.clear();
    counts_.At(id).store(0, std::memory_order_relaxed);
  }
  clients_.clear();
}

void ServerCore::Resume() {
  std::lock_guard lock(mutex_);
  running_ = true;
}

}  // namespace vtp::view
