#include "dds/participant_cache.h"

#include <map>
#include <mutex>
#include <tuple>
#include <utility>

namespace vtp::dds {
namespace {

using Key = std::tuple<int, Transport, SecurityConfig, DiscoveryConfig>;

struct Cache {
  std::mutex mutex;
  std::map<Key, std::weak_ptr<Participant>> entries;  // guarded by mutex
};

Cache& TheCache() {
  // Leaked on purpose: a participant released during static destruction (a stage held
  // by a static) must still find the cache.
  static Cache* const cache = new Cache;
  return *cache;
}

}  // namespace

std::shared_ptr<Participant> SharedParticipant(const ParticipantOptions& options) {
  ParticipantOptions resolved = options;
  resolved.domain_id = ResolveDomainId(options.domain_id);
  const Key key{resolved.domain_id, resolved.transport, resolved.security, resolved.discovery};
  Cache& cache = TheCache();
  // Creation happens under the lock, so two threads asking at once share one participant.
  std::lock_guard lock(cache.mutex);
  std::weak_ptr<Participant>& slot = cache.entries[key];
  if (std::shared_ptr<Participant> alive = slot.lock()) return alive;
  auto participant = std::make_shared<Participant>(resolved);
  slot = participant;
  return participant;
}

int SharedParticipantCount() {
  Cache& cache = TheCache();
  std::lock_guard lock(cache.mutex);
  int n = 0;
  for (const auto& [key, entry] : cache.entries) n += entry.expired() ? 0 : 1;
  return n;
}

}  // namespace vtp::dds
