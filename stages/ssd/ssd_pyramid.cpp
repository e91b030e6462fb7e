#include "stages/ssd/ssd_pyramid.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#ifdef __SSE2__
#include <emmintrin.h>
#endif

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

#ifdef __SSE2__
// Four bilinear samples at (px, py) (inside the image), SSE2. Offsets are formed in float,
// exact below 2^24 (regions are far smaller), since SSE2 has no 32-bit multiply.
inline __m128 Bilinear4(const std::uint8_t* data, std::size_t step, __m128 px, __m128 py) {
  const __m128i ix = _mm_cvttps_epi32(px);
  const __m128i iy = _mm_cvttps_epi32(py);
  const __m128 fx = _mm_sub_ps(px, _mm_cvtepi32_ps(ix));
  const __m128 fy = _mm_sub_ps(py, _mm_cvtepi32_ps(iy));
  const __m128 offset_f = _mm_add_ps(
      _mm_mul_ps(_mm_cvtepi32_ps(iy), _mm_set1_ps(static_cast<float>(step))), _mm_cvtepi32_ps(ix));
  alignas(16) std::int32_t o[4];
  _mm_store_si128(reinterpret_cast<__m128i*>(o), _mm_cvtps_epi32(offset_f));
  // Each pixel's two horizontal neighbours as one 16-bit load, for the row and the next.
  const auto pair = [&](std::size_t at) {
    std::uint16_t v;
    std::memcpy(&v, data + at, sizeof v);
    return static_cast<int>(v);
  };
  const __m128i top = _mm_setr_epi32(pair(o[0]), pair(o[1]), pair(o[2]), pair(o[3]));
  const __m128i bottom =
      _mm_setr_epi32(pair(o[0] + step), pair(o[1] + step), pair(o[2] + step), pair(o[3] + step));
  const __m128i low = _mm_set1_epi32(0xff);
  const __m128 p00 = _mm_cvtepi32_ps(_mm_and_si128(top, low));
  const __m128 p01 = _mm_cvtepi32_ps(_mm_srli_epi32(top, 8));
  const __m128 p10 = _mm_cvtepi32_ps(_mm_and_si128(bottom, low));
  const __m128 p11 = _mm_cvtepi32_ps(_mm_srli_epi32(bottom, 8));
  const __m128 t = _mm_add_ps(p00, _mm_mul_ps(fx, _mm_sub_ps(p01, p00)));
  const __m128 b = _mm_add_ps(p10, _mm_mul_ps(fx, _mm_sub_ps(p11, p10)));
  return _mm_add_ps(t, _mm_mul_ps(fy, _mm_sub_ps(b, t)));
}
#endif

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
        int i = 0;
#ifdef __SSE2__
        const __m128 lane = _mm_setr_ps(0, 1, 2, 3);
        // Offsets in float are exact only below 2^24.
        const bool exact = static_cast<double>(img.rows) * static_cast<double>(step) < 16777216.0;
        for (; exact && i + 4 <= w; i += 4) {
          const __m128 fi = _mm_add_ps(_mm_set1_ps(static_cast<float>(i)), lane);
          const __m128 px = _mm_add_ps(_mm_set1_ps(ux), _mm_mul_ps(fi, _mm_set1_ps(dux)));
          const __m128 py = _mm_add_ps(_mm_set1_ps(uy), _mm_mul_ps(fi, _mm_set1_ps(duy)));
          _mm_storeu_ps(row_out + i, Bilinear4(data, step, px, py));
        }
#endif
        for (; i < w; ++i) {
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
