#pragma once
/// @file
/// Eigen vectors to and from vtp.v1.Vector2 and Vector3 (geometry.proto), for the
/// converters that hold vectors in their messages. Finiteness is the caller's check.

#include <Eigen/Core>

#include "vtp/geometry.pb.h"

namespace vtp::convert {

inline void SetVector(const Eigen::Vector2d& in, v1::Vector2* out) {
  out->set_x(in.x());
  out->set_y(in.y());
}

inline void SetVector(const Eigen::Vector3d& in, v1::Vector3* out) {
  out->set_x(in.x());
  out->set_y(in.y());
  out->set_z(in.z());
}

inline Eigen::Vector2d ToEigen(const v1::Vector2& in) { return {in.x(), in.y()}; }

inline Eigen::Vector3d ToEigen(const v1::Vector3& in) { return {in.x(), in.y(), in.z()}; }

}  // namespace vtp::convert
