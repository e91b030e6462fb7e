#include "stages/builtin_catalog.h"

#include "stages/fusion/grasp_supervisor.h"
#include "stages/fusion/point_cloud.h"
#include "stages/fusion/tactile_servo.h"
#include "stages/fusion/twist_fusion_stage.h"
#include "stages/fusion/visual_servo.h"
#include "stages/io/contact_sink.h"
#include "stages/io/dds_publish.h"
#include "stages/io/dds_subscribe.h"
#include "stages/io/frame_sink.h"
#include "stages/io/record.h"
#include "stages/io/replay.h"
#include "stages/sim/camera_sim.h"
#include "stages/sim/optical_sim.h"
#include "stages/sim/plant_camera.h"
#include "stages/sim/plant_optical.h"
#include "stages/sim/plant_sim.h"
#include "stages/sim/servo_float.h"
#include "stages/sim/tactile_sim.h"
#include "stages/sim/tool_script.h"
#include "stages/tactile/contact_features.h"
#include "stages/tactile/optical_contacts.h"
#include "stages/tactile/optical_forces_sink.h"
#include "stages/tactile/optical_three_axis.h"
#include "stages/tactile/shear_slip.h"
#include "stages/tactile/taxel_calibration.h"
#include "stages/vision/image_servo.h"
#include "stages/vision/marker_pose.h"
#include "stages/vision/marker_pose_sink.h"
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
    c.Add<OpticalContacts>();
    c.Add<CameraSim>();
    c.Add<PlantSim>();
    c.Add<PlantCamera>();
    c.Add<PlantOptical>();
    c.Add<ToolScript>();
    c.Add<ServoFloatGrasp>();
    c.Add<MarkerPoseStage>();
    c.Add<MarkerPoseSink>();
    c.Add<ImageServo>();
    c.Add<VideoSource>();
    c.Add<Record>();
    c.Add<Replay>();
    c.Add<io::DdsPublish>();
    c.Add<io::DdsSubscribe>();
    c.Add<SsdTracker>();
    c.Add<GraspSupervisor>();
    c.Add<TactileServo>();
    c.Add<TwistFusion>();
    c.Add<VisualServo>();
    c.Add<PointCloudStage>();
    return c;
  }();
  return catalog;
}

}  // namespace vtp
