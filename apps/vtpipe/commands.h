#pragma once
/// @file
/// The `vtpipe` subcommands. Exit codes: 0 success (also after SIGINT/SIGTERM), 1 a
/// stage failed at run time, 2 a bad graph, parameter or command line.

#include <string>
#include <vector>

namespace vtp::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitStageFailed = 1;
inline constexpr int kExitBadConfig = 2;

struct RunArgs {
  std::string graph;
  double duration_s = 0;
  long long frames = 0;
  std::vector<std::string> overrides;
  std::string stats_json;
  bool free_run = false;
  bool no_rt = false;  ///< --no-rt: the groups' priority and lock_memory are ignored
  double refresh_s = 1.0;
  std::string view;  ///< --view [ADDR:]PORT: serve the live view (adds a `view:` section)
};

/// `vtpipe calibrate`: fit a taxel calibration from known loads (calibrate_command.cpp).
struct CalibrateArgs {
  bool sim = false;                    ///< record the session from TactileSim
  std::vector<std::string> overrides;  ///< TactileSim parameters, name=value
  std::string csv;                     ///< or read it from this CSV
  std::string pressure_csv;            ///< companion per-taxel pressures of `field` frames
  int rows = 0;
  int cols = 0;
  long long sensor_id = 0;
  bool wrap_columns = false;
  bool inverted = false;
  std::string out;  ///< calibration file to write
  bool json = false;
  bool no_coupling = false;
  bool no_saturation = false;
  bool no_drift = false;
  bool scan_ghost = false;              ///< also fit the one-sided ghost of a row-scanned array
  bool lab_session = false;             ///< --sim: record a lab session (lab_calibration_session.h)
  bool response_table = false;          ///< the response curve from the uniform loads, not exp
  double crosstalk_kernel_pitches = 0;  ///< > 0: fit a coupling kernel of this radius
  std::string response_shape = "exponential";  ///< the fit's response: exponential | monotone
  int response_segments = 8;                   ///< monotone: segments of the curve
  std::string write_csv;                       ///< --sim: also write the recording as CSV here
  std::string write_pressure;                  ///<   and its pressure fields here
  int levels = 8;
  double max_pa = 40e3;
  int frames_per_level = 20;
  int press_frames = 400;
};

int Run(const RunArgs& args);
int Calibrate(const CalibrateArgs& args);
int Validate(const std::string& graph, const std::vector<std::string>& overrides);
int Stages(bool json);

}  // namespace vtp::cli
