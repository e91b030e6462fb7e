#pragma once
/// @file
/// Every stage kind vtpipe ships, in one explicit list.

#include "pipeline/catalog.h"

namespace vtp {

/// The catalog of built-in stage kinds.
const Catalog& BuiltinCatalog();

}  // namespace vtp
