#include "pipeline/catalog.h"

#include <algorithm>

#include "pipeline/check.h"

namespace vtp {

std::vector<PortInfo> DescribePorts(const Stage& stage) {
  std::vector<PortInfo> ports;
  for (const InputPortBase* in : stage.inputs()) {
    ports.push_back({in->name(), std::string(in->type_name()), true, in->mode(), in->optional()});
  }
  for (const OutputPortBase* out : stage.outputs()) {
    ports.push_back({out->name(), std::string(out->type_name()), false, InputMode::kQueue, false});
  }
  return ports;
}

void Catalog::AddKind(KindInfo info) {
  VTP_CHECK(Find(info.kind) == nullptr);
  kinds_.push_back(std::move(info));
}

void Catalog::AddSection(GraphSection section) {
  static constexpr std::string_view kRuntimeKeys[] = {"name", "clock", "groups", "stages",
                                                      "connections"};
  for (std::string_view key : kRuntimeKeys) VTP_CHECK(section.key != key);
  for (const GraphSection& s : sections_) VTP_CHECK(s.key != section.key);
  VTP_CHECK(static_cast<bool>(section.expand));
  sections_.push_back(std::move(section));
}

const KindInfo* Catalog::Find(std::string_view kind) const {
  for (const KindInfo& k : kinds_) {
    if (k.kind == kind) return &k;
  }
  return nullptr;
}

namespace {
std::size_t EditDistance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      const bool same = std::tolower(a[i - 1]) == std::tolower(b[j - 1]);
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (same ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}
}  // namespace

std::string Catalog::Suggest(std::string_view kind) const {
  std::string best;
  std::size_t best_distance = kind.size() / 2 + 2;
  for (const KindInfo& k : kinds_) {
    const std::size_t d = EditDistance(kind, k.kind);
    if (d < best_distance) {
      best_distance = d;
      best = k.kind;
    }
  }
  return best;
}

}  // namespace vtp
