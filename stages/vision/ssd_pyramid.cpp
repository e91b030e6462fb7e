#include "stages/vision/ssd_pyramid.h"

#include <algorithm>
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

// Reflect-101 border (cv::pyrDown's), clamped for images narrower than the kernel.
inline int Reflect(int i, int n) {
  if (i < 0) i = -i;
  if (i >= n) i = 2 * n - 2 - i;
  return std::clamp(i, 0, n - 1);
}

}  // namespace

void PyrDown(const cv::Mat& src, cv::Mat& dst, std::vector<int>& row) {
  const int w = src.cols;
  const int h = src.rows;
  const int dw = dst.cols;
  const int dh = dst.rows;
  row.resize(static_cast<std::size_t>(w) + 4);
  int* v = row.data() + 2;  // v[-2 .. w + 1]
  for (int y = 0; y < dh; ++y) {
    const std::uint8_t* r[5];
    for (int k = 0; k < 5; ++k) r[k] = src.ptr<std::uint8_t>(Reflect(2 * y - 2 + k, h));
    for (int x = 0; x < w; ++x) {
      v[x] = r[0][x] + r[4][x] + 4 * (r[1][x] + r[3][x]) + 6 * r[2][x];
    }
    v[-1] = v[Reflect(-1, w)];
    v[-2] = v[Reflect(-2, w)];
    v[w] = v[Reflect(w, w)];
    v[w + 1] = v[Reflect(w + 1, w)];
    std::uint8_t* out = dst.ptr<std::uint8_t>(y);
    for (int x = 0; x < dw; ++x) {
      const int* c = v + 2 * x;
      out[x] = static_cast<std::uint8_t>((c[-2] + c[2] + 4 * (c[-1] + c[1]) + 6 * c[0] + 128) >> 8);
    }
  }
}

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
    PyrDown(src, views_[l], row_);
  }
}

namespace {

// The whole grid is inside (2 × 2 neighbourhoods included): its image is convex (a
// projective warp with w > 0 at the corners keeps the grid on one side of the horizon),
// so its four corners decide.
bool GridInside(const cv::Mat& img, const Eigen::Matrix3d& G, bool projective, double cx,
                double cy) {
  const double max_x = img.cols - 1.001;
  const double max_y = img.rows - 1.001;
  for (const double x : {-cx, cx}) {
    for (const double y : {-cy, cy}) {
      const double w = projective ? G(2, 0) * x + G(2, 1) * y + G(2, 2) : 1.0;
      if (!(w > 1e-9)) return false;
      const double px = (G(0, 0) * x + G(0, 1) * y + G(0, 2)) / w;
      const double py = (G(1, 0) * x + G(1, 1) * y + G(1, 2)) / w;
      if (!(px >= 0.001 && py >= 0.001 && px <= max_x && py <= max_y)) return false;
    }
  }
  return true;
}

inline float Bilinear(const std::uint8_t* data, std::size_t step, float px, float py) {
  const int ix = static_cast<int>(px);
  const int iy = static_cast<int>(py);
  const float fx = px - static_cast<float>(ix);
  const float fy = py - static_cast<float>(iy);
  const std::uint8_t* p = data + static_cast<std::size_t>(iy) * step + ix;
  const float top = p[0] + fx * (static_cast<float>(p[1]) - p[0]);
  const float bottom = p[step] + fx * (static_cast<float>(p[step + 1]) - p[step]);
  return top + fy * (bottom - top);
}

}  // namespace

int SampleWarpedGrid(const cv::Mat& img, const Eigen::Matrix3d& G, bool projective, int w, int h,
                     float* out) {
  const int max_x = img.cols - 1;
  const int max_y = img.rows - 1;
  const std::size_t step = img.step[0];
  const std::uint8_t* data = img.data;
  const double cx = 0.5 * (w - 1);
  const double cy = 0.5 * (h - 1);
  if (GridInside(img, G, projective, cx, cy)) {
    // Fast path: no bounds checks; positions from the row start (no accumulated error).
    for (int j = 0; j < h; ++j) {
      const double y = j - cy;
      const float ux = static_cast<float>(G(0, 0) * -cx + G(0, 1) * y + G(0, 2));
      const float uy = static_cast<float>(G(1, 0) * -cx + G(1, 1) * y + G(1, 2));
      const float dux = static_cast<float>(G(0, 0));
      const float duy = static_cast<float>(G(1, 0));
      float* row_out = out + static_cast<std::ptrdiff_t>(j) * w;
      if (!projective) {
        for (int i = 0; i < w; ++i) {
          const float fi = static_cast<float>(i);
          row_out[i] = Bilinear(data, step, ux + fi * dux, uy + fi * duy);
        }
      } else {
        const float uw = static_cast<float>(G(2, 0) * -cx + G(2, 1) * y + G(2, 2));
        const float duw = static_cast<float>(G(2, 0));
        for (int i = 0; i < w; ++i) {
          const float fi = static_cast<float>(i);
          const float inv = 1.0f / (uw + fi * duw);
          row_out[i] = Bilinear(data, step, (ux + fi * dux) * inv, (uy + fi * duy) * inv);
        }
      }
    }
    return 0;
  }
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
