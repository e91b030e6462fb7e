#pragma once
/// @file
/// The text form of SSD patch lists, shared by the SsdTracker stage's `patches` parameter
/// and `vtpipe track --init`: entries separated by ';', each `[name:]x,y,w,h` in pixels of
/// the first frame (x, y the top-left pixel), e.g. "tip_l:100,80,32,32; tip_r:300,80,32,32".
/// Unnamed entries are called patch_0, patch_1, ... by position.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace vtp::ssd {

struct PatchSpec {
  std::string name;
  int x = 0;
  int y = 0;
  int width = 0;
  int height = 0;
};

/// Parses `text`; on failure returns nullopt and sets `error` to what is wrong and where
/// (the entry's position and text). An empty list is an error.
std::optional<std::vector<PatchSpec>> ParsePatchList(std::string_view text, std::string& error);

/// `[name:]path` entries separated by ';' (template image files).
struct TemplateSpec {
  std::string name;
  std::string path;
};
std::optional<std::vector<TemplateSpec>> ParseTemplateList(std::string_view text,
                                                           std::string& error);

}  // namespace vtp::ssd
