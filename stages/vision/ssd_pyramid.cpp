#include "stages/vision/ssd_pyramid.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "pipeline/check.h"

namespace vtp::ssd {
namespace {

// A rows × cols CV_8UC1 view into `buffer`, which grows (the only allocation) if needed.
cv::Mat View(cv::Mat& buffer, int rows, int cols) {
  if (buffer.empty() || buffer.rows < rows || buffer.cols < cols) {
    buffer.create(std::max(rows, buffer.rows) + 16, std::max(cols, buffer.cols) + 16, CV_8UC1);
  }
  return buffer(cv::Rect(0, 0, cols, rows));
}

}  // namespace

cv::Mat GreyRegion(const cv::Mat& frame, const cv::Rect& rect, cv::Mat& buffer) {
  if (frame.type() == CV_8UC1) return frame(rect);
  cv::Mat out = View(buffer, rect.height, rect.width);
  const int code = frame.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY;
  cv::cvtColor(frame(rect), out, code);
  return out;
}

void RoiPyramid::Build(const cv::Mat& frame, const cv::Rect& roi, int levels) {
  VTP_CHECK(levels >= 1 && levels <= kMaxLevels);
  origin_ = roi.tl();
  levels_ = levels;
  views_[0] = GreyRegion(frame, roi, grey_);
  for (int l = 1; l < levels; ++l) {
    const cv::Mat& src = views_[l - 1];
    const int rows = (src.rows + 1) / 2;
    const int cols = (src.cols + 1) / 2;
    views_[l] = View(buffers_[l], rows, cols);
    cv::pyrDown(src, views_[l], cv::Size(cols, rows));
  }
}

int SampleWarpedGrid(const cv::Mat& img, const Eigen::Matrix3d& G, bool projective, int w, int h,
                     float* out) {
  const int max_x = img.cols - 1;
  const int max_y = img.rows - 1;
  const std::size_t step = img.step[0];
  const std::uint8_t* data = img.data;
  const double cx = 0.5 * (w - 1);
  const double cy = 0.5 * (h - 1);
  int outside = 0;
  for (int j = 0; j < h; ++j) {
    const double y = j - cy;
    // Values at i = 0 and their increments along the row.
    double ux = G(0, 0) * -cx + G(0, 1) * y + G(0, 2);
    double uy = G(1, 0) * -cx + G(1, 1) * y + G(1, 2);
    double uw = projective ? G(2, 0) * -cx + G(2, 1) * y + G(2, 2) : 1.0;
    const double dux = G(0, 0);
    const double duy = G(1, 0);
    const double duw = projective ? G(2, 0) : 0.0;
    float* row_out = out + static_cast<std::ptrdiff_t>(j) * w;
    for (int i = 0; i < w; ++i) {
      double px = ux;
      double py = uy;
      if (projective) {
        const double inv = 1.0 / uw;
        px *= inv;
        py *= inv;
        uw += duw;
      }
      ux += dux;
      uy += duy;
      // Written so that NaN lands outside too.
      if (!(px >= 0 && py >= 0 && px < max_x && py < max_y)) {
        row_out[i] = -1.0f;
        ++outside;
        continue;
      }
      const int ix = static_cast<int>(px);
      const int iy = static_cast<int>(py);
      const double fx_floor = ix;
      const double fy_floor = iy;
      const float fx = static_cast<float>(px - fx_floor);
      const float fy = static_cast<float>(py - fy_floor);
      const std::uint8_t* p = data + static_cast<std::size_t>(iy) * step + ix;
      const float top = p[0] + fx * (static_cast<float>(p[1]) - p[0]);
      const float bottom = p[step] + fx * (static_cast<float>(p[step + 1]) - p[step]);
      row_out[i] = top + fy * (bottom - top);
    }
  }
  return outside;
}

}  // namespace vtp::ssd
