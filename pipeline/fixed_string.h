#pragma once
/// @file
/// FixedString<N>: a short name (a frame id, a patch name) stored inline, so payloads that
/// carry names stay trivially copyable and never allocate in a ring.

#include <algorithm>
#include <array>
#include <cstddef>
#include <string>
#include <string_view>

namespace vtp {

/// At most N − 1 characters; longer input is cut (callers validate lengths at
/// configuration time, where a clear error can name the parameter).
template <std::size_t N>
class FixedString {
 public:
  static constexpr std::size_t kCapacity = N - 1;
  FixedString() = default;
  FixedString(std::string_view text) { assign(text); }  // NOLINT: implicit by design

  void assign(std::string_view text) {
    size_ = static_cast<unsigned char>(std::min(text.size(), kCapacity));
    std::copy_n(text.data(), size_, chars_.data());
    chars_[size_] = '\0';
  }
  std::string_view view() const { return {chars_.data(), size_}; }
  std::string str() const { return std::string(view()); }
  const char* c_str() const { return chars_.data(); }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  friend bool operator==(const FixedString& a, const FixedString& b) {
    return a.view() == b.view();
  }

 private:
  static_assert(N >= 2 && N <= 256);
  std::array<char, N> chars_{};
  unsigned char size_ = 0;
};

}  // namespace vtp
