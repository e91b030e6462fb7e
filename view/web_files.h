#pragma once
/// @file
/// The built-in web page: every file of view/web/, embedded at build time
/// (view/embed_web.cmake), for ServerOptions::files.

#include <map>
#include <string>

#include "view/foxglove_server.h"

namespace vtp::view {

/// HTTP path ("/" and "/index.html" for index.html, "/<name>" for the others) -> file,
/// with its content type from the extension.
std::map<std::string, StaticFile> BuiltinWebFiles();

}  // namespace vtp::view
