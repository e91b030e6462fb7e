#pragma once
/// @file
/// The pure conversions behind Ros2Publisher: in-process payload → ROS 2 message. Each
/// returns false when the payload has nothing to publish (an invalid MarkerPose).
///
/// header.stamp is the `stamp_ns` given (the message's, in UTC: Ros2Publisher adds the
/// graph's offset) split as builtin_interfaces/Time.
/// header.frame_id is `frame_id` when it is not empty, else per type below.
///
/// Twist → TwistStamped: linear_m_s, angular_rad_s as they are; frame_id default the
///   twist's expressed_in frame (its base when that is empty). ROS 2 TwistStamped has one
///   frame, so body and base do not travel.
/// MarkerPose → PoseStamped: X_WO when has_world, else X_CO; frame_id default "world"
///   or "camera_<camera_id>" accordingly. Not published when !valid (its pose is stale).
/// ContactSet → WrenchStamped, the load on the sensor in the sensor frame (x along
///   columns, y along rows, z the outward surface normal, origin at the centre of taxel
///   (0, 0); frame_id default "tactile_<sensor_id>"):
///   - force = Σ f_i n_i with f_i the contact's normal force (force_n) and n_i its
///     normal: (0, 0, 1) on a flat sensor, (sin φ_i, 0, cos φ_i) on a cylindrical one
///     (φ_i = phi_rad, 0 on flat sensors). So a press reads +z.
///   - The tangential (shear) force is NOT included: ContactSet carries the centroid's
///     shear displacement (m), not a tangential force, and converting one into the other
///     would need a skin stiffness that the message does not have. Only the normal
///     components above are filled.
///   - torque = Σ p_i × (f_i n_i) about the frame origin, with p_i = (x_m, y_m, 0) the
///     contact centroid. Exact for a flat sensor (there τ = (Σ y f, −Σ x f, 0), so the
///     centre of pressure is (−τ_y, τ_x) / F_z); on a cylinder, p_i is the centroid on the
///     unrolled surface, an approximation (ContactSet has no radius).
///   An empty ContactSet gives a zero wrench (published: "no load" is information).

#include <cstdint>
#include <string_view>

#include "dds/ros2/geometry_msgs.h"
#include "stages/fusion/fusion_types.h"
#include "stages/tactile/tactile_frame.h"
#include "stages/vision/vision_types.h"

namespace vtp::io {

bool ToRos2(const Twist& twist, std::int64_t stamp_ns, std::string_view frame_id,
            dds::ros2::TwistStamped& out);
bool ToRos2(const MarkerPose& pose, std::int64_t stamp_ns, std::string_view frame_id,
            dds::ros2::PoseStamped& out);
bool ToRos2(const ContactSet& contacts, std::int64_t stamp_ns, std::string_view frame_id,
            dds::ros2::WrenchStamped& out);

}  // namespace vtp::io
