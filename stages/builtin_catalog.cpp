#include "stages/builtin_catalog.h"

#include "stages/camera_sim/camera_sim.h"
#include "stages/camera_sim/plant_camera.h"
#include "stages/dds/dds_publish.h"
#include "stages/dds/dds_subscribe.h"
#include "stages/dds/discovery_section.h"
#include "stages/dds/publish_section.h"
#include "stages/dds/security_section.h"
#include "stages/fusion/tactile_servo.h"
#include "stages/fusion/twist_fusion_stage.h"
#include "stages/image_servo/image_servo.h"
#include "stages/io/contact_sink.h"
#include "stages/io/frame_sink.h"
#include "stages/marker/marker_pose.h"
#include "stages/marker/marker_pose_sink.h"
#include "stages/plant/plant_optical.h"
#include "stages/plant/plant_sim.h"
#include "stages/plant/servo_float.h"
#include "stages/plant/tool_script.h"
#include "stages/record/record.h"
#include "stages/record/record_section.h"
#include "stages/record/replay.h"
#include "stages/serial/serial_tactile.h"
#include "stages/sim/optical_sim.h"
#include "stages/sim/tactile_sim.h"
#include "stages/ssd/ssd_tracker.h"
#include "stages/supervisor/grasp_supervisor.h"
#include "stages/tactile/contact_features.h"
#include "stages/tactile/optical_contacts.h"
#include "stages/tactile/optical_forces_sink.h"
#include "stages/tactile/optical_three_axis.h"
#include "stages/tactile/shear_slip.h"
#include "stages/tactile/taxel_calibration.h"
#include "stages/view/view.h"
#include "stages/view/view_section.h"
#include "stages/vision/video_source.h"
#include "stages/visual_servo/point_cloud.h"
#include "stages/visual_servo/visual_servo.h"

namespace vtp {

const Catalog& BuiltinCatalog() {
  static const Catalog catalog = [] {
    Catalog c;
    c.Add<TactileSim>();
    c.Add<SerialTactile>();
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
    c.Add<View>();
    c.Add<io::DdsPublish>();
    c.Add<io::DdsSubscribe>();
    c.Add<SsdTracker>();
    c.Add<GraspSupervisor>();
    c.Add<TactileServo>();
    c.Add<TwistFusion>();
    c.Add<VisualServo>();
    c.Add<PointCloudStage>();
    c.AddSection(io::PublishSection());
    c.AddSection(RecordSection());
    c.AddSection(ViewSection());
    c.AddSection(io::SecuritySection());   // after every section that makes DDS stages
    c.AddSection(io::DiscoverySection());  // last: it sets every DDS stage made before
    return c;
  }();
  return catalog;
}

}  // namespace vtp
