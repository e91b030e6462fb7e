#include "stages/builtin_catalog.h"

#include "stages/io/contact_sink.h"
#include "stages/io/frame_sink.h"
#include "stages/sim/camera_sim.h"
#include "stages/sim/optical_sim.h"
#include "stages/sim/tactile_sim.h"
#include "stages/tactile/contact_features.h"
#include "stages/tactile/optical_forces_sink.h"
#include "stages/tactile/optical_three_axis.h"
#include "stages/tactile/shear_slip.h"
#include "stages/tactile/taxel_calibration.h"
#include "stages/vision/ssd_tracker.h"
#include "stages/vision/video_source.h"

namespace vtp {

const Catalog& BuiltinCatalog() {
  static const Catalog catalog = [] {
    Catalog c;
    c.Add<TactileSim>();
    c.Add<FrameSink>();
    c.Add<ContactSink>();
    c.Add<ContactFeatures>();
    c.Add<ShearSlip>();
    c.Add<TaxelCalibration>();
    c.Add<OpticalThreeAxis>();
    c.Add<OpticalSim>();
    c.Add<OpticalForcesSink>();
    c.Add<CameraSim>();
    c.Add<VideoSource>();
    c.Add<SsdTracker>();
    return c;
  }();
  return catalog;
}

}  // namespace vtp
