// `vtpipe track`: the SSD tracker on image files. The patches are taken from the first
// image at --init's boxes and tracked through the rest, in order. One line per image and
// patch (text, or JSON lines with --json). Exit 2 for a bad --init, an unreadable image,
// an image of another size than the first, or a box that does not fit the first image.

#include "apps/vtpipe/track_command.h"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "apps/vtpipe/commands.h"
#include "apps/vtpipe/json_output.h"
#include "stages/ssd/ssd_patch_spec.h"
#include "stages/ssd/ssd_patch_tracker.h"
#include "stages/ssd/ssd_warp.h"

namespace vtp::cli {
namespace {

struct TrackArgs {
  std::vector<std::string> images;
  std::string init;
  std::string warp = "affine";
  int levels = 3;
  int max_iterations = 30;
  double reacquire_residual = 25;
  int search_radius_px = 32;
  bool normalize = false;
  bool json = false;
};

void PrintResult(const TrackArgs& args, std::size_t frame, const std::string& image,
                 const std::string& name, WarpKind kind, const ssd::SsdPatchResult& r) {
  const int n = ssd::ParameterCount(kind);
  if (args.json) {
    Json parameters = Json::array();
    for (int i = 0; i < n; ++i) parameters.push_back(Rounded(r.parameters[i], "%.6g"));
    PrintJsonLine(
        std::cout,
        {{"frame", frame},
         {"image", image},
         {"patch", name},
         {"warp", ssd::WarpKindName(kind)},
         {"parameters", std::move(parameters)},
         {"center_px", {Rounded(r.center_px.x(), "%.4f"), Rounded(r.center_px.y(), "%.4f")}},
         {"residual", Rounded(r.residual, "%.4f")},
         {"converged", r.converged},
         {"reacquired", r.reacquired},
         {"iterations", r.iterations}});
    return;
  }
  char buf[64];
  std::ostringstream out;
  std::snprintf(buf, sizeof buf, "%.3f %.3f", r.center_px.x(), r.center_px.y());
  out << frame << " " << image << " " << name << " center " << buf << " residual ";
  std::snprintf(buf, sizeof buf, "%.3f", r.residual);
  out << buf << " converged " << (r.converged ? "yes" : "no") << (r.reacquired ? " reacquired" : "")
      << " iterations " << r.iterations << " " << ssd::WarpKindName(kind);
  for (int i = 0; i < n; ++i) {
    std::snprintf(buf, sizeof buf, " %.6g", r.parameters[i]);
    out << buf;
  }
  std::cout << out.str() << "\n";
}

int Track(const TrackArgs& args) {
  std::string error;
  const auto specs = ssd::ParsePatchList(args.init, error);
  if (!specs) {
    std::cerr << "vtpipe track: --init: " << error << "\n";
    return kExitBadConfig;
  }
  const auto kind = ssd::ParseWarpKind(args.warp);
  if (!kind) {
    std::cerr << "vtpipe track: --warp " << args.warp
              << ": must be translation, similarity, affine or homography\n";
    return kExitBadConfig;
  }
  ssd::SsdOptions options;
  options.warp = *kind;
  options.pyramid_levels = args.levels;
  options.max_iterations = args.max_iterations;
  options.reacquire_residual = args.reacquire_residual;
  options.search_radius_px = args.search_radius_px;
  options.normalize = args.normalize;

  std::vector<std::unique_ptr<ssd::SsdPatchTracker>> trackers;
  cv::Size size;
  for (std::size_t f = 0; f < args.images.size(); ++f) {
    const std::string& path = args.images[f];
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) {
      std::cerr << "vtpipe track: no such file '" << path << "' (image " << f + 1 << ")\n";
      return kExitBadConfig;
    }
    const cv::Mat image = cv::imread(path, cv::IMREAD_GRAYSCALE);
    if (image.empty()) {
      std::cerr << "vtpipe track: cannot decode the image '" << path << "' (image " << f + 1
                << ")\n";
      return kExitBadConfig;
    }
    if (f == 0) {
      size = image.size();
      for (const ssd::PatchSpec& s : *specs) {
        try {
          trackers.push_back(std::make_unique<ssd::SsdPatchTracker>(options));
          trackers.back()->Init(image, cv::Rect(s.x, s.y, s.width, s.height));
        } catch (const std::invalid_argument& e) {
          std::cerr << "vtpipe track: --init patch '" << s.name << "' in '" << path
                    << "': " << e.what() << "\n";
          return kExitBadConfig;
        }
      }
    } else if (image.size() != size) {
      std::cerr << "vtpipe track: '" << path << "' is " << image.cols << " x " << image.rows
                << ", the first image " << size.width << " x " << size.height << "\n";
      return kExitBadConfig;
    }
    for (std::size_t k = 0; k < trackers.size(); ++k) {
      const ssd::SsdPatchResult& r = f == 0 ? trackers[k]->result() : trackers[k]->Track(image);
      PrintResult(args, f, path, (*specs)[k].name, *kind, r);
    }
  }
  std::cout.flush();
  return kExitOk;
}

}  // namespace

void RegisterTrackCommand(CLI::App& app, CommandList& commands) {
  auto args = std::make_shared<TrackArgs>();
  CLI::App* cmd = app.add_subcommand(
      "track",
      "SSD-track patches through image files (inverse-compositional Gauss-Newton on a\n"
      "pyramid of each patch's region, local exhaustive re-acquisition). Patches are cut\n"
      "from the first image at --init. Prints per image and patch: centre, RMS residual,\n"
      "converged, iterations and the warp parameters (docs/vision.md); JSON lines with\n"
      "--json. Exit 2 on a bad --init or an unreadable image.");
  cmd->add_option("images", args->images, "image files, in order")->required();
  cmd->add_option("--init", args->init, "boxes in the first image: [name:]x,y,w,h[;...]")
      ->required();
  cmd->add_option("--warp", args->warp, "translation | similarity | affine | homography");
  cmd->add_option("--levels", args->levels, "pyramid levels")->check(CLI::Range(1, 6));
  cmd->add_option("--max-iterations", args->max_iterations, "Gauss-Newton iterations per level")
      ->check(CLI::Range(1, 500));
  cmd->add_option("--reacquire-residual", args->reacquire_residual,
                  "RMS residual (grey levels) above which the patch is searched for")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--search-radius", args->search_radius_px,
                  "re-acquisition search half-width, px (0: none)")
      ->check(CLI::Range(0, 512));
  cmd->add_flag("--normalize", args->normalize, "photometric normalization (mean and gain)");
  cmd->add_flag("--json", args->json, "print JSON lines");
  commands.emplace_back(cmd, [args] { return Track(*args); });
}

}  // namespace vtp::cli
