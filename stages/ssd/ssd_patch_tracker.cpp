#include "stages/ssd/ssd_patch_tracker.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/LU>
#include <opencv2/imgproc.hpp>

#include "pipeline/check.h"
#include "stages/ssd/ssd_warp.h"

namespace vtp::ssd {
namespace {

constexpr int kMinLevelSide = 6;  // smallest template side at the coarsest level
constexpr int kMinTemplateSide = 8;
constexpr int kMinFullWarpSide = 12;

// Σ x·y with independent partial sums, which the compiler vectorizes (a plain float
// reduction it may not reorder).
float Dot(const float* x, const float* y, int n) {
  float acc[8] = {};
  int k = 0;
  for (; k + 8 <= n; k += 8) {
    for (int j = 0; j < 8; ++j) acc[j] += x[k + j] * y[k + j];
  }
  float sum = ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]));
  for (; k < n; ++k) sum += x[k] * y[k];
  return sum;
}

Eigen::Matrix3d Scale(double s) { return Eigen::Vector3d(s, s, 1).asDiagonal(); }

Eigen::Vector2d Center(const Eigen::Matrix3d& H_c) {
  return Eigen::Vector2d(H_c(0, 2), H_c(1, 2)) / H_c(2, 2);
}

std::string BoxText(const cv::Rect& box) {
  return std::to_string(box.x) + "," + std::to_string(box.y) + "," + std::to_string(box.width) +
         "," + std::to_string(box.height);
}

}  // namespace

SsdPatchTracker::SsdPatchTracker(const SsdOptions& options) : options_(options) {
  if (options_.pyramid_levels < 1 || options_.pyramid_levels > RoiPyramid::kMaxLevels) {
    throw std::invalid_argument("pyramid_levels " + std::to_string(options_.pyramid_levels) +
                                " is outside 1.." + std::to_string(RoiPyramid::kMaxLevels));
  }
}

void SsdPatchTracker::Init(const cv::Mat& frame, const cv::Rect& box) {
  if (frame.empty() || frame.depth() != CV_8U ||
      (frame.channels() != 1 && frame.channels() != 3 && frame.channels() != 4)) {
    throw std::invalid_argument("frame is not an 8-bit grey, BGR or BGRA image");
  }
  if (box.width < kMinTemplateSide || box.height < kMinTemplateSide) {
    throw std::invalid_argument("patch " + BoxText(box) + " is smaller than " +
                                std::to_string(kMinTemplateSide) + " x " +
                                std::to_string(kMinTemplateSide) + " px");
  }
  if ((box & cv::Rect(0, 0, frame.cols, frame.rows)) != box) {
    throw std::invalid_argument("patch " + BoxText(box) + " is not inside the " +
                                std::to_string(frame.cols) + " x " + std::to_string(frame.rows) +
                                " image");
  }
  BuildTemplate(frame, box);
  cv::Mat buffer;
  template_u8_ = GreyRegion(frame, box, buffer).clone();
  H_c_ = TranslationMatrix(box.x + center_offset_.x(), box.y + center_offset_.y());
  velocity_px_.setZero();
  initialized_ = true;
  Publish(Attempt{H_c_, 0, true, false, 0}, false, true);
}

void SsdPatchTracker::InitFromTemplate(const cv::Mat& template_image) {
  Init(template_image, cv::Rect(0, 0, template_image.cols, template_image.rows));
}

void SsdPatchTracker::Locate(const cv::Mat& frame) {
  VTP_CHECK(initialized_);
  if (frame.cols < width_ || frame.rows < height_) {
    throw std::invalid_argument("image is smaller than the template");
  }
  cv::Mat buffer;
  const cv::Mat grey = GreyRegion(frame, cv::Rect(0, 0, frame.cols, frame.rows), buffer);
  cv::Mat scores;
  cv::matchTemplate(grey, template_u8_, scores,
                    options_.normalize ? cv::TM_CCOEFF_NORMED : cv::TM_SQDIFF);
  cv::Point min_loc;
  cv::Point max_loc;
  cv::minMaxLoc(scores, nullptr, nullptr, &min_loc, &max_loc);
  const cv::Point loc = options_.normalize ? max_loc : min_loc;
  H_c_ = TranslationMatrix(loc.x + center_offset_.x(), loc.y + center_offset_.y());
  velocity_px_.setZero();
  Publish(Attempt{H_c_, 0, true, false, 0}, false, true);
}

void SsdPatchTracker::SetWarp(const Eigen::Matrix3d& H_tl) {
  H_c_ = H_tl * TranslationMatrix(center_offset_.x(), center_offset_.y());
  H_c_ /= H_c_(2, 2);
  velocity_px_.setZero();
}

Eigen::Matrix3d SsdPatchTracker::warp() const {
  Eigen::Matrix3d h = H_c_ * TranslationMatrix(-center_offset_.x(), -center_offset_.y());
  return h / h(2, 2);
}

void SsdPatchTracker::BuildTemplate(const cv::Mat& frame, const cv::Rect& box) {
  width_ = box.width;
  height_ = box.height;
  center_offset_ = Eigen::Vector2d(0.5 * (width_ - 1), 0.5 * (height_ - 1));
  levels_ = 1;
  while (levels_ < options_.pyramid_levels &&
         std::lround(width_ / double(1 << levels_)) >= kMinLevelSide &&
         std::lround(height_ / double(1 << levels_)) >= kMinLevelSide) {
    ++levels_;
  }
  // The template's own pyramid, with context around the box (replicated past the frame).
  const int pad = (4 << levels_) + 4;
  const cv::Rect wanted(box.x - pad, box.y - pad, box.width + 2 * pad, box.height + 2 * pad);
  const cv::Rect have = wanted & cv::Rect(0, 0, frame.cols, frame.rows);
  cv::Mat buffer;
  const cv::Mat grey = GreyRegion(frame, have, buffer);
  cv::Mat padded;
  cv::copyMakeBorder(grey, padded, have.y - wanted.y, wanted.br().y - have.br().y,
                     have.x - wanted.x, wanted.br().x - have.br().x, cv::BORDER_REPLICATE);
  RoiPyramid pyramid;
  pyramid.Build(padded, cv::Rect(0, 0, padded.cols, padded.rows), levels_);

  const Eigen::Matrix3d H_c =
      TranslationMatrix(box.x + center_offset_.x(), box.y + center_offset_.y());
  std::vector<float> bordered;
  for (int l = 0; l < levels_; ++l) {
    const double s = 1 << l;
    const int w = static_cast<int>(std::lround(width_ / s));
    const int h = static_cast<int>(std::lround(height_ / s));
    const Eigen::Matrix3d G =
        TranslationMatrix(-wanted.x / s, -wanted.y / s) * Scale(1 / s) * H_c * Scale(s);
    bordered.assign(static_cast<std::size_t>(w + 2) * (h + 2), 0.0f);
    const int outside = SampleWarpedGrid(pyramid.level(l), G, false, w + 2, h + 2, bordered.data());
    VTP_CHECK(outside == 0);
    // A template of fewer than kMinFullWarpSide pixels a side determines its translation
    // but not its shape: such coarse levels estimate translation only (with the full warp
    // an 8 × 8 level oscillated for 30 iterations without gaining accuracy).
    const WarpKind kind =
        std::min(w, h) < kMinFullWarpSide ? WarpKind::kTranslation : options_.warp;
    if (!BuildTemplateLevel(kind, bordered.data(), w, h, options_.normalize, template_[l])) {
      throw std::invalid_argument("patch " + BoxText(box) + " has too little texture for a " +
                                  std::string(WarpKindName(options_.warp)) + " warp (level " +
                                  std::to_string(l) + ")");
    }
  }
  warped_.assign(static_cast<std::size_t>(width_) * height_, 0.0f);
}

cv::Rect SsdPatchTracker::RegionFor(const Eigen::Matrix3d& H_c, const cv::Size& frame_size,
                                    int extra_px) const {
  const double hx = 0.5 * (width_ + 1);
  const double hy = 0.5 * (height_ + 1);
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const Eigen::Vector2d& corner : {Eigen::Vector2d(-hx, -hy), Eigen::Vector2d(hx, -hy),
                                        Eigen::Vector2d(-hx, hy), Eigen::Vector2d(hx, hy)}) {
    const Eigen::Vector2d u = ApplyWarp(H_c, corner);
    if (!u.allFinite()) return cv::Rect();
    x0 = std::min(x0, u.x());
    y0 = std::min(y0, u.y());
    x1 = std::max(x1, u.x());
    y1 = std::max(y1, u.y());
  }
  // Filter support and the coarse grid's reach: a few pixels of the coarsest level.
  const double grow = options_.margin_px + extra_px + 3 * (1 << (levels_ - 1));
  x0 = std::max(x0 - grow, 0.0);
  y0 = std::max(y0 - grow, 0.0);
  x1 = std::min(x1 + grow, frame_size.width - 1.0);
  y1 = std::min(y1 + grow, frame_size.height - 1.0);
  if (x1 - x0 < 2 || y1 - y0 < 2) return cv::Rect();
  const int ix0 = static_cast<int>(std::floor(x0));
  const int iy0 = static_cast<int>(std::floor(y0));
  return cv::Rect(ix0, iy0, static_cast<int>(std::ceil(x1)) - ix0 + 1,
                  static_cast<int>(std::ceil(y1)) - iy0 + 1);
}

template <int kNp>
SsdPatchTracker::LevelOutcome SsdPatchTracker::IterateLevel(int level, Eigen::Matrix3d& G) {
  const SsdTemplateLevel& t = template_[level];
  const int n = t.width * t.height;
  const cv::Mat& img = pyramid_.level(level);
  const bool projective = options_.warp == WarpKind::kHomography;
  const Eigen::Matrix<double, kNp, kNp> h_inv =
      t.hessian_inverse.template topLeftCorner<kNp, kNp>();
  const double hx = 0.5 * (t.width - 1);
  const double hy = 0.5 * (t.height - 1);
  // Coarse levels only need to land in the next level's basin.
  const double epsilon = level == 0 ? options_.epsilon_px : std::max(options_.epsilon_px, 0.05);
  const float* sd = t.steepest_descent.data();
  const float* values = t.values.data();
  float* warped = warped_.data();
  LevelOutcome out;
  for (int it = 0; it < options_.max_iterations; ++it) {
    const int outside = SampleWarpedGrid(img, G, projective, t.width, t.height, warped);
    if (outside > options_.max_outside_fraction * n) {
      out.lost = true;
      return out;
    }
    const int valid = n - outside;
    float offset = 0;
    float gain = 1;
    if (options_.normalize) {
      double sum = 0;
      double sum_sq = 0;
      for (int k = 0; k < n; ++k) {
        const double v = warped[k];
        if (v < 0) continue;
        sum += v;
        sum_sq += v * v;
      }
      const double mean = sum / valid;
      const double var = sum_sq / valid - mean * mean;
      if (!(var > 1e-6)) {
        out.lost = true;
        return out;
      }
      offset = static_cast<float>(mean);
      gain = static_cast<float>(t.stddev / std::sqrt(var));
    }
    // Residuals in place (0 where the sample fell outside), then Σ e² and Σ SD_a · e.
    for (int k = 0; k < n; ++k) {
      const float v = warped[k];
      warped[k] = v < 0 ? 0.0f : (v - offset) * gain - values[k];
    }
    const double sse = Dot(warped, warped, n);
    float b[kNp];
    for (int a = 0; a < kNp; ++a) b[a] = Dot(sd + static_cast<std::ptrdiff_t>(a) * n, warped, n);
    out.residual = std::sqrt(sse / valid);
    Eigen::Matrix<double, kNp, 1> bv;
    for (int a = 0; a < kNp; ++a) bv[a] = b[a];
    const Eigen::Matrix<double, kNp, 1> dp = h_inv * bv;
    const Eigen::Matrix3d m = IncrementMatrix(t.kind, dp.data());
    G = G * m.inverse();
    if (projective) G /= G(2, 2);
    ++out.iterations;
    const double det = G(0, 0) * G(1, 1) - G(0, 1) * G(1, 0);
    if (!G.allFinite() || !(det > 0.04 && det < 25)) {
      out.lost = true;
      return out;
    }
    double motion = 0;
    for (const Eigen::Vector2d& corner : {Eigen::Vector2d(-hx, -hy), Eigen::Vector2d(hx, -hy),
                                          Eigen::Vector2d(-hx, hy), Eigen::Vector2d(hx, hy)}) {
      motion = std::max(motion, (ApplyWarp(m, corner) - corner).norm());
    }
    if (motion < epsilon) {
      out.converged = true;
      break;
    }
  }
  return out;
}

SsdPatchTracker::LevelOutcome SsdPatchTracker::IterateLevelDispatch(int level, Eigen::Matrix3d& G) {
  switch (template_[level].kind) {
    case WarpKind::kTranslation:
      return IterateLevel<2>(level, G);
    case WarpKind::kSimilarity:
      return IterateLevel<4>(level, G);
    case WarpKind::kAffine:
      return IterateLevel<6>(level, G);
    case WarpKind::kHomography:
      return IterateLevel<8>(level, G);
  }
  return IterateLevel<2>(level, G);
}

SsdPatchTracker::Attempt SsdPatchTracker::RunPyramid(const cv::Mat& frame,
                                                     const Eigen::Matrix3d& start) {
  Attempt a;
  a.H_c = start;
  const cv::Rect roi = RegionFor(start, frame.size(), 0);
  if (roi.area() == 0) return a;
  pyramid_.Build(frame, roi, levels_);
  const double ox = roi.x;
  const double oy = roi.y;
  Eigen::Matrix3d H = start;
  for (int l = levels_ - 1; l >= 0; --l) {
    const double s = 1 << l;
    Eigen::Matrix3d G = TranslationMatrix(-ox / s, -oy / s) * Scale(1 / s) * H * Scale(s);
    const LevelOutcome r = IterateLevelDispatch(l, G);
    a.iterations += r.iterations;
    if (r.lost) return a;
    H = Scale(s) * TranslationMatrix(ox / s, oy / s) * G * Scale(1 / s);
    a.residual = r.residual;
    a.converged = r.converged;
  }
  a.H_c = H / H(2, 2);
  a.lost = false;
  return a;
}

bool SsdPatchTracker::Reacquire(const cv::Mat& frame, const Eigen::Matrix3d& start,
                                Eigen::Matrix3d& found) {
  const int r = options_.search_radius_px;
  const cv::Size size(width_ + 2 * r, height_ + 2 * r);
  // Window pixel (i, j) is template coordinate (i − r, j − r) under the predicted warp.
  const Eigen::Matrix3d A = start * TranslationMatrix(-center_offset_.x(), -center_offset_.y()) *
                            TranslationMatrix(-r, -r);
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const Eigen::Vector2d& corner :
       {Eigen::Vector2d(0, 0), Eigen::Vector2d(size.width - 1, 0),
        Eigen::Vector2d(0, size.height - 1), Eigen::Vector2d(size.width - 1, size.height - 1)}) {
    const Eigen::Vector2d u = ApplyWarp(A, corner);
    if (!u.allFinite()) return false;
    x0 = std::min(x0, u.x());
    y0 = std::min(y0, u.y());
    x1 = std::max(x1, u.x());
    y1 = std::max(y1, u.y());
  }
  x0 = std::max(std::floor(x0) - 2, 0.0);
  y0 = std::max(std::floor(y0) - 2, 0.0);
  x1 = std::min(std::ceil(x1) + 2, frame.cols - 1.0);
  y1 = std::min(std::ceil(y1) + 2, frame.rows - 1.0);
  if (x1 - x0 < width_ || y1 - y0 < height_) return false;
  const cv::Rect box(static_cast<int>(x0), static_cast<int>(y0), static_cast<int>(x1 - x0) + 1,
                     static_cast<int>(y1 - y0) + 1);
  const cv::Mat grey = GreyRegion(frame, box, search_grey_);
  const Eigen::Matrix3d A_box = TranslationMatrix(-box.x, -box.y) * A;
  cv::Mat map(3, 3, CV_64F);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) map.at<double>(i, j) = A_box(i, j);
  }
  search_window_.create(size, CV_8UC1);
  if (options_.warp == WarpKind::kHomography) {
    cv::warpPerspective(grey, search_window_, map, size, cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                        cv::BORDER_REPLICATE);
  } else {
    cv::warpAffine(grey, search_window_, map.rowRange(0, 2), size,
                   cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_REPLICATE);
  }
  cv::matchTemplate(search_window_, template_u8_, match_scores_,
                    options_.normalize ? cv::TM_CCOEFF_NORMED : cv::TM_SQDIFF);
  cv::Point min_loc;
  cv::Point max_loc;
  cv::minMaxLoc(match_scores_, nullptr, nullptr, &min_loc, &max_loc);
  const cv::Point loc = options_.normalize ? max_loc : min_loc;
  found = start * TranslationMatrix(loc.x - r, loc.y - r);
  return true;
}

const SsdPatchResult& SsdPatchTracker::Track(const cv::Mat& frame) {
  VTP_CHECK(initialized_);
  Eigen::Matrix3d start = H_c_;
  if (options_.predict_motion) {
    start = TranslationMatrix(velocity_px_.x(), velocity_px_.y()) * H_c_;
  }
  Attempt a = RunPyramid(frame, start);
  const auto bad = [&](const Attempt& x) {
    return x.lost || !(x.residual <= options_.reacquire_residual);
  };
  bool reacquired = false;
  int iterations = a.iterations;
  if (bad(a) && options_.search_radius_px > 0) {
    Eigen::Matrix3d found;
    if (Reacquire(frame, start, found)) {
      const Attempt b = RunPyramid(frame, found);
      iterations += b.iterations;
      if (!b.lost && (a.lost || b.residual < a.residual)) {
        a = b;
        reacquired = true;
      }
    }
  }
  a.iterations = iterations;
  Publish(a, reacquired, !bad(a));
  return result_;
}

void SsdPatchTracker::Publish(const Attempt& a, bool reacquired, bool accepted) {
  if (accepted) {
    // A re-acquisition's jump is not a velocity to keep predicting with.
    velocity_px_ =
        reacquired ? Eigen::Vector2d::Zero() : Eigen::Vector2d(Center(a.H_c) - Center(H_c_));
    H_c_ = a.H_c;
  } else {
    velocity_px_.setZero();
  }
  result_.H_tl = warp();
  result_.parameters = ParametersFromMatrix(options_.warp, result_.H_tl);
  result_.center_px = Center(H_c_);
  result_.residual = a.residual;
  result_.converged = accepted && a.converged;
  result_.reacquired = reacquired;
  result_.lost = !accepted;
  result_.iterations = a.iterations;
}

}  // namespace vtp::ssd
