#include "stages/builtin_catalog.h"

#include "stages/io/frame_sink.h"
#include "stages/sim/tactile_sim.h"

namespace vtp {

const Catalog& BuiltinCatalog() {
  static const Catalog catalog = [] {
    Catalog c;
    c.Add<TactileSim>();
    c.Add<FrameSink>();
    return c;
  }();
  return catalog;
}

}  // namespace vtp
