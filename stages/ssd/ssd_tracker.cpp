#include "stages/ssd/ssd_tracker.h"

#include <stdexcept>

#include <opencv2/imgcodecs.hpp>

#include "pipeline/config_error.h"
#include "stages/ssd/ssd_patch_spec.h"
#include "stages/ssd/ssd_warp.h"

namespace vtp {
void SsdTrackerParams::Check(ParamCheck& c) const {
  c.Require(!patches.empty() || !template_files.empty(), "patches", patches,
            "give at least one patch (or template_files)");
  std::string error;
  bool parsed = true;
  std::size_t count = 0;
  if (!patches.empty()) {
    const auto list = ssd::ParsePatchList(patches, error);
    c.Require(list.has_value(), "patches", patches, error);
    parsed = parsed && list.has_value();
    if (list) count += list->size();
  }
  if (!template_files.empty()) {
    const auto list = ssd::ParseTemplateList(template_files, error);
    c.Require(list.has_value(), "template_files", template_files, error);
    parsed = parsed && list.has_value();
    if (list) count += list->size();
  }
  c.Require(!parsed || count <= static_cast<std::size_t>(TrackedPatches::kMaxPatches), "patches",
            patches,
            "at most " + std::to_string(TrackedPatches::kMaxPatches) +
                " patches in all (with template_files)");
}

ssd::SsdOptions SsdTrackerParams::Options() const {
  ssd::SsdOptions o;
  o.warp = *ssd::ParseWarpKind(warp);
  o.pyramid_levels = pyramid_levels;
  o.max_iterations = max_iterations;
  o.epsilon_px = epsilon_px;
  o.reacquire_residual = reacquire_residual;
  o.search_radius_px = search_radius_px;
  o.margin_px = margin_px;
  o.normalize = normalize;
  o.predict_motion = predict_motion;
  return o;
}

void FillTrackedPatch(std::string_view name, WarpKind kind, const ssd::SsdPatchResult& r,
                      TrackedPatches::Patch& out) {
  out.name.assign(name);
  out.warp = kind;
  out.parameters = r.parameters;
  out.center_px = r.center_px;
  out.residual = r.residual;
  out.converged = r.converged;
  out.reacquired = r.reacquired;
  out.iterations = r.iterations;
}

SsdTracker::SsdTracker(const Params& p) : params_(p) {
  ValidateParams(params_);
  options_ = params_.Options();
  std::string error;
  if (!params_.patches.empty()) {
    const std::vector<ssd::PatchSpec> specs = *ssd::ParsePatchList(params_.patches, error);
    for (const ssd::PatchSpec& s : specs) {
      names_.push_back(s.name);
      boxes_.emplace_back(s.x, s.y, s.width, s.height);
    }
  }
  if (!params_.template_files.empty()) {
    const std::vector<ssd::TemplateSpec> specs =
        *ssd::ParseTemplateList(params_.template_files, error);
    for (const ssd::TemplateSpec& t : specs) names_.push_back(t.name);
  }
}

void SsdTracker::Start() {
  template_images_.clear();
  if (params_.template_files.empty()) return;
  std::string error;
  const std::vector<ssd::TemplateSpec> specs =
      *ssd::ParseTemplateList(params_.template_files, error);
  for (const ssd::TemplateSpec& t : specs) {
    cv::Mat image = cv::imread(t.path, cv::IMREAD_GRAYSCALE);
    if (image.empty()) {
      throw ConfigError("template_files", "template_files: cannot read the image '" + t.path +
                                              "' (template '" + t.name + "')");
    }
    template_images_.push_back(image);
  }
}

void SsdTracker::InitTrackers(const cv::Mat& image) {
  trackers_.clear();
  trackers_.reserve(names_.size());
  cv::Mat grey;
  for (std::size_t k = 0; k < names_.size(); ++k) {
    trackers_.emplace_back(options_);
    try {
      if (k < boxes_.size()) {
        trackers_.back().Init(image, boxes_[k]);
      } else {
        trackers_.back().InitFromTemplate(template_images_[k - boxes_.size()]);
        trackers_.back().Locate(image);
      }
    } catch (const std::invalid_argument& e) {
      throw ConfigError(k < boxes_.size() ? "patches" : "template_files",
                        "patch '" + names_[k] + "' in the first frame: " + e.what());
    }
  }
  size_ = image.size();
  type_ = image.type();
  initialized_ = true;
}

void SsdTracker::Process() {
  if (!frames.Read(message_)) return;
  const cv::Mat image = message_.payload.image.View();
  if (image.empty() || (initialized_ && (image.size() != size_ || image.type() != type_))) {
    CountBadInput();
    return;
  }
  const bool first = !initialized_;
  if (first) InitTrackers(image);
  out_.camera_id = message_.payload.camera_id;
  out_.count = static_cast<std::int32_t>(trackers_.size());
  for (std::size_t k = 0; k < trackers_.size(); ++k) {
    const ssd::SsdPatchResult& r = first ? trackers_[k].result() : trackers_[k].Track(image);
    FillTrackedPatch(names_[k], options_.warp, r, out_.patches[k]);
  }
  patches.Emit(out_, message_.origin_ns);
}

}  // namespace vtp
