#pragma once
/// @file
/// Parsing of vector-valued parameters of VisualServo and PointCloud ("x y z" strings,
/// "w x y z" quaternions), each error a ConfigError naming the field.

#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "stages/tactile/tactile_frame.h"

namespace vtp::visual {

/// Three finite numbers separated by spaces or commas. @throws ConfigError.
Eigen::Vector3d ParseVector3(const std::string& text, const std::string& field);
/// As ParseVector3, then normalised; zero is refused unless `allow_zero`.
Eigen::Vector3d ParseDirection(const std::string& text, const std::string& field,
                               bool allow_zero = false);
/// X from "x y z" and a unit quaternion "w x y z" (norm within 1e-3 of 1). @throws ConfigError.
Eigen::Isometry3d ParsePose(const std::string& xyz, const std::string& quat_wxyz,
                            const std::string& xyz_field, const std::string& quat_field);

/// Rules for Satisfies in Visit: each accepts exactly what the parser above accepts.
bool IsVector3(const std::string& text);
/// A direction ParseDirection takes (non-zero, or zero when `allow_zero`).
bool IsDirection(const std::string& text, bool allow_zero = false);
/// Four numbers "w x y z" whose norm is within 1e-3 of 1, as ParsePose takes.
bool IsUnitQuaternion(const std::string& text);
/// A frame name that fits FixedString<32>.
bool IsFrameName(const std::string& name);
inline constexpr const char* kVector3Rule = "3 finite numbers \"x y z\" (spaces or commas)";
inline constexpr const char* kFrameNameRule = "1 to 31 characters";

enum class CentroidResult { kOk, kNoContact, kNotFinite };
/// The force-weighted centroid p_c^s = (x, y, 0) of the contacts of a set on a flat
/// sensor; kNoContact when none has positive force, kNotFinite when a value is not finite.
CentroidResult ContactCentroid(const ContactSet& set, Eigen::Vector3d& p_c_S_m);

}  // namespace vtp::visual
