#pragma once
/// @file
/// What `vtpipe plot` draws, read out of a .vtlog: the records of every stream whose type
/// (the channel's protobuf name, looked up in the wire registry) the figures use, decoded
/// into the in-process payloads through the schemas' FromProto (so a record the pipeline
/// would reject is skipped and counted, not plotted), reduced to time series.
///
/// Time is the record's stamp in seconds from the first record's stamp.

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "stages/fusion/fusion_types.h"

namespace vtp::plot {

/// A problem that stops plotting: a missing or unreadable log, nothing to plot, an
/// unwritable output directory. The message names the file or directory.
class PlotError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Series {
  std::string label;
  std::vector<double> t_s;
  std::vector<double> y;
  bool empty() const { return t_s.empty(); }
  void Add(double t, double v) {
    t_s.push_back(t);
    y.push_back(v);
  }
};

/// A PhaseEvent: the supervisor entered `to` (a vtp.v1.FusionPhase value) at t_s.
struct PhaseChange {
  double t_s = 0;
  int from = 0;
  int to = 0;
  std::string reason;
};

struct LogData {
  std::string path;
  double end_s = 0;  ///< the last record's time
  std::uint64_t records = 0;
  std::uint64_t skipped = 0;          ///< records that did not decode as their type
  std::vector<std::string> warnings;  ///< damage and undecodable records, for stderr
  std::vector<std::string> streams;   ///< "stream (Type)" of every channel, for messages

  // Normal force per finger, N, from the best source present (see the .cpp): PlantTruth
  // contacts, else each ContactSet stream's total, else GripperCommand.finger_force_n.
  std::vector<Series> plant_forces;
  std::vector<Series> contact_set_forces;
  std::vector<Series> command_forces;
  std::vector<Series> desired_force;  ///< GripperCommand.desired_force_n, N

  std::vector<Series> contact_errors;   ///< TactileServoStatus Δx, Δy, mm
  std::vector<Series> position_errors;  ///< PlantTruth: object vs grasp centre and start, mm
  std::vector<Series> visual_errors;    ///< ServoStatus |e|, px
  std::vector<Series> ft_force;         ///< PlantTruth |F| of the mount's F/T sensor, N
  std::vector<PhaseChange> phases;

  std::unique_ptr<PointCloud> cloud;  ///< the last PointCloud, if any
  std::string cloud_stream;
  double cloud_t_s = 0;

  /// The finger forces figure 1 draws: the first non-empty source above.
  const std::vector<Series>& finger_forces() const;
};

/// Reads `path`. Throws PlotError naming the file when it is missing or its header is
/// not a .vtlog; damage after the header is skipped (the reader resynchronises) and
/// reported in `warnings`.
LogData ReadLog(const std::string& path);

}  // namespace vtp::plot
