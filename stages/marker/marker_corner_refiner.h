#pragma once
/// @file
/// Sub-pixel refinement of a marker's four corners, after detection.
///
/// `kEdges` (the default of MarkerPose) fits a straight line to each side of the black
/// square and intersects neighbouring lines. Each side contributes a few dozen edge
/// points, found on profiles along the side's normal: where the grey level crosses halfway
/// between the black border and the white quiet zone, then (cells of 3.6 px or more, quiet
/// sides) where a sharp step between the two levels would hold the profile's area, which
/// does not depend on the edge's sub-pixel phase. So the corner uses every pixel of the
/// two sides instead of a small window around it. With
/// lens distortion the lines are fitted in undistorted normalized coordinates (where
/// sides are straight) and the corners distorted back.
///
/// `kSubpix` is cv::cornerSubPix with a half-window of `subpix_window_cells` × the
/// marker's cell size: OpenCV 4.6's default 5 px half-window reaches past the black
/// border cell of small tags into the data bits and pulls their corners outward.
/// Corners follow OpenCV's convention: the centre of the top-left pixel is (0, 0).

#include <array>

#include <opencv2/core.hpp>

namespace vtp {

enum class CornerRefinement {
  kNone,    ///< the detector's corners as they are
  kSubpix,  ///< cv::cornerSubPix, window scaled to the cell size
  kEdges,   ///< line fit to the four sides (most accurate)
};

struct CornerRefinerOptions {
  CornerRefinement method = CornerRefinement::kEdges;
  double subpix_window_cells = 0.3;  ///< kSubpix half-window, in cells
  double min_contrast = 10;          ///< grey levels between border and quiet zone
};

/// The camera a refiner may undistort with; an empty distortion means none.
struct RefinerCamera {
  cv::Matx33d camera_matrix = cv::Matx33d::eye();
  cv::Mat distortion;
};

/// Refines `corners` (OpenCV order) in place in the 8-bit grey image `gray`;
/// `cells_across` is the marker's width in cells, black border included (8 for
/// 36h11). Returns false (corners unchanged) when a side has too little contrast.
bool RefineMarkerCorners(const cv::Mat& gray, int cells_across, const CornerRefinerOptions& options,
                         const RefinerCamera* camera, std::array<cv::Point2f, 4>& corners);

}  // namespace vtp
