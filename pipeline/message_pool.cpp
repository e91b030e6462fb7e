#include "pipeline/message_pool.h"

#include <atomic>

namespace vtp {

std::uint64_t ThisThreadToken() {
  static std::atomic<std::uint64_t> next{1};
  static constinit thread_local std::uint64_t token = 0;
  if (token == 0) token = next.fetch_add(1, std::memory_order_relaxed);
  return token;
}

}  // namespace vtp
