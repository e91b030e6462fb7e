#pragma once
/// @file
/// Numbers written in one string parameter ("0.1 0 0", "1, 0, 0, 0"), as poses, vectors
/// and pixels are given in graph files.

#include <cstddef>
#include <string>
#include <vector>

namespace vtp {

/// The `count` finite numbers in `text`, separated by spaces or commas. Throws ConfigError
/// naming `field`, the text and the rule otherwise.
std::vector<double> ParseNumberList(const std::string& text, const std::string& field,
                                    std::size_t count);

}  // namespace vtp
