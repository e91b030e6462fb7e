// libFuzzer target for the text users write: graph files (ParseGraphConfig) and the
// tactile calibration files (ReadCalibrationFile, ReadTactileFiltersPwl). Any bytes must
// give a result or the project's own error — diagnostics for a graph, ConfigError for a
// file — with no crash, hang or other exception; a calibration file that reads must
// write back (WriteCalibrationFile) and read again to the same data, and a TaxelCalibrator
// must take it and calibrate frames (zeros, mid-scale, the ADC rails, NaN) with it.

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/config_error.h"
#include "pipeline/graph_config.h"
#include "pipeline/graph_section.h"
#include "stages/dds/publish_section.h"
#include "stages/record/record_section.h"
#include "stages/tactile/calibration_core.h"
#include "stages/tactile/calibration_file.h"

namespace {

/// A file of this process's own in /dev/shm (a RAM disk), or /tmp without one.
std::string ScratchPath(const char* name) {
  const char* dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
  return std::string(dir) + "/vtp_config_fuzz_" + std::to_string(getpid()) + "_" + name;
}

/// A calibrator made from a file that read (small ones: a 1024 × 1024 file is valid but
/// slow to factorize) calibrates a few frames.
void Calibrate(const vtp::CalibrationData& data) {
  if (data.taxels() > 4096) return;
  vtp::TaxelCalibratorOptions options;
  options.tare_frames = 1;
  vtp::TaxelCalibrator calibrator(data, options);  // the reader's data must be usable
  const auto n = static_cast<std::size_t>(data.taxels());
  std::vector<float> raw(n), out(n);
  for (const float level : {0.0f, 2048.0f, 4095.0f, std::nanf(""), 100.0f}) {
    for (std::size_t i = 0; i < n; ++i) raw[i] = i % 3 == 0 ? level : 100.0f + i % 7;
    (void)calibrator.Calibrate(raw, 1.0 / 1900, out);
  }
}

void CheckCalibrationFile(const std::string& text) {
  static const std::string in = ScratchPath("in.yaml");
  static const std::string out = ScratchPath("out.yaml");
  {
    std::ofstream file(in, std::ios::binary | std::ios::trunc);
    file << text;
    if (!file) std::abort();  // the fuzzer's own scratch, not the input's fault
  }
  std::optional<vtp::CalibrationData> data;
  try {
    data = vtp::ReadCalibrationFile(in);
  } catch (const vtp::ConfigError&) {
  }
  if (data) {
    vtp::WriteCalibrationFile(out, *data);  // what reads must write: any throw is a bug
    if (!(vtp::ReadCalibrationFile(out) == *data)) std::abort();
    Calibrate(*data);
  }
  try {
    (void)vtp::ReadTactileFiltersPwl(in);
  } catch (const vtp::ConfigError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<vtp::Diagnostic> diagnostics;
  static const std::vector<vtp::GraphSection> sections = {vtp::io::PublishSection(),
                                                          vtp::RecordSection()};
  (void)vtp::ParseGraphConfig(text, "fuzz.yaml", diagnostics, &sections);
  CheckCalibrationFile(text);
  return 0;
}
