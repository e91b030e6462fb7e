#include "stages/ssd/ssd_patch_spec.h"

#include <charconv>

namespace vtp::ssd {
namespace {

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> Split(std::string_view s, char sep) {
  std::vector<std::string_view> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = s.find(sep, start);
    parts.push_back(
        s.substr(start, end == std::string_view::npos ? s.size() - start : end - start));
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  return parts;
}

bool ParseInt(std::string_view s, int& out) {
  s = Trim(s);
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && ptr == s.data() + s.size() && !s.empty();
}

// Splits "name:rest" (a name is letters, digits, '_', '-', '.'); no name: empty.
void SplitName(std::string_view entry, std::string_view& name, std::string_view& rest) {
  const std::size_t colon = entry.find(':');
  name = colon == std::string_view::npos ? std::string_view() : Trim(entry.substr(0, colon));
  rest = colon == std::string_view::npos ? entry : entry.substr(colon + 1);
}

std::string Where(std::size_t k, std::string_view entry) {
  return "entry " + std::to_string(k + 1) + " '" + std::string(Trim(entry)) + "'";
}

}  // namespace

std::optional<std::vector<PatchSpec>> ParsePatchList(std::string_view text, std::string& error) {
  std::vector<PatchSpec> out;
  const std::vector<std::string_view> entries = Split(text, ';');
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const std::string_view entry = Trim(entries[k]);
    if (entry.empty() && k + 1 == entries.size() && k > 0) break;  // trailing ';'
    std::string_view name;
    std::string_view rest;
    SplitName(entry, name, rest);
    const std::vector<std::string_view> fields = Split(rest, ',');
    PatchSpec p;
    if (fields.size() != 4 || !ParseInt(fields[0], p.x) || !ParseInt(fields[1], p.y) ||
        !ParseInt(fields[2], p.width) || !ParseInt(fields[3], p.height)) {
      error = Where(k, entry) + ": expected [name:]x,y,w,h (integers, pixels)";
      return std::nullopt;
    }
    if (p.width <= 0 || p.height <= 0) {
      error = Where(k, entry) + ": width and height must be > 0";
      return std::nullopt;
    }
    p.name = name.empty() ? "patch_" + std::to_string(k) : std::string(name);
    for (const PatchSpec& q : out) {
      if (q.name == p.name) {
        error = Where(k, entry) + ": the name '" + p.name + "' is used twice";
        return std::nullopt;
      }
    }
    out.push_back(p);
  }
  if (out.empty()) {
    error = "no patch given (expected [name:]x,y,w,h[;...])";
    return std::nullopt;
  }
  return out;
}

std::optional<std::vector<TemplateSpec>> ParseTemplateList(std::string_view text,
                                                           std::string& error) {
  std::vector<TemplateSpec> out;
  const std::vector<std::string_view> entries = Split(text, ';');
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const std::string_view entry = Trim(entries[k]);
    if (entry.empty() && k + 1 == entries.size() && k > 0) break;
    std::string_view name;
    std::string_view rest;
    SplitName(entry, name, rest);
    TemplateSpec t;
    t.path = std::string(Trim(rest));
    if (t.path.empty()) {
      error = Where(k, entry) + ": expected [name:]path";
      return std::nullopt;
    }
    t.name = name.empty() ? "template_" + std::to_string(k) : std::string(name);
    out.push_back(t);
  }
  if (out.empty()) {
    error = "no template given";
    return std::nullopt;
  }
  return out;
}

}  // namespace vtp::ssd
