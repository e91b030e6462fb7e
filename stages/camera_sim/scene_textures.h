#pragma once
/// @file
/// Textures of CameraSim's planes (CV_32FC1, grey levels 0..255).

#include <cstdint>

#include <opencv2/aruco.hpp>
#include <opencv2/core/mat.hpp>

namespace vtp {

/// Grey levels of a printed marker (not 0 and 255: noise then clips neither end).
inline constexpr float kMarkerBlack = 30;
inline constexpr float kMarkerWhite = 225;

/// One texel per marker cell: the marker's bits inside its one-cell black border, inside
/// a white quiet zone of `quiet_zone_cells` cells on each side. The marker itself spans
/// the central (bits + 2) cells. @throws std::invalid_argument for an id the dictionary lacks.
cv::Mat MarkerTexture(cv::aruco::PREDEFINED_DICTIONARY_NAME dictionary, int id,
                      int quiet_zone_cells);
/// Cells across the marker's black square (dictionary bits + 2).
int MarkerCells(cv::aruco::PREDEFINED_DICTIONARY_NAME dictionary);

/// Smooth random texture: `texels` × `texels` white noise, Gaussian-smoothed with sigma
/// `smooth_texels`, scaled to mean 128 and standard deviation `contrast`, clipped to 0..255.
cv::Mat RandomTexture(std::uint64_t seed, int texels, double smooth_texels, double contrast);

/// `squares` × `squares` checkerboard of grey levels 128 ± contrast, one texel per square
/// (render with nearest lookup).
cv::Mat CheckerTexture(int squares, double contrast);

}  // namespace vtp
