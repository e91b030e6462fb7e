#pragma once
/// @file
/// The parameters of SerialTactile (stages/serial/serial_tactile.h), in a header of
/// their own so that the decoder factory builds decoders from them without the stage.

#include <string>

#include "pipeline/params.h"
#include "stages/serial/frame_decoder.h"
#include "stages/serial/serial_port.h"

namespace vtp::serial {

struct SerialTactileParams {
  std::string device = "/dev/ttyUSB0";
  int baud = 921600;
  std::string protocol = "csv";
  int rows = 16;
  int cols = 16;
  double pitch_m = 0.005;
  int sensor_id = 0;
  std::string layout = "flat";
  double radius_m = 0;
  double reopen_initial_s = 0.05;
  double reopen_max_s = 2.0;
  int queue_capacity = 256;
  double poll_period_s = 0.0005;
  // protocol csv
  bool csv_device_time_column = false;
  double csv_device_ticks_per_s = 1e6;
  int csv_max_line_bytes = 65536;

  template <class V>
  void Visit(V& v) {
    v("device", device,
      "serial device path (/dev/ttyUSB0, /dev/ttyACM0, /dev/serial/by-id/..., a pty)")
        .NotEmpty();
    v("baud", baud, "line rate, a standard one (e.g. 115200, 921600, 1000000, 3000000)")
        .Satisfies("a standard baud rate", [](int b) { return IsSupportedBaud(b); });
    v("protocol", protocol, "wire protocol: dsacon32m, framed (binary, CRC) or csv (text lines)")
        .OneOf({"dsacon32m", "framed", "csv"});
    v("rows", rows, "taxel rows of the array").InRange(1, kMaxDecodedTaxels);
    v("cols", cols, "taxel columns of the array").InRange(1, kMaxDecodedTaxels);
    v("pitch_m", pitch_m, "taxel pitch").Positive();
    v("sensor_id", sensor_id,
      "TactileFrame.sensor_id; a device with several matrices emits sensor_id + matrix")
        .InRange(0, 1'000'000);
    v("layout", layout, "sensor surface: flat, or cylinder (columns wrap)")
        .OneOf({"flat", "cylinder"});
    v("radius_m", radius_m, "cylinder radius (layout cylinder)").NonNegative();
    v("reopen_initial_s", reopen_initial_s,
      "first wait before reopening a vanished or absent device; doubles per failure")
        .Positive();
    v("reopen_max_s", reopen_max_s, "longest wait between reopen attempts")
        .AtLeastField(reopen_initial_s, "reopen_initial_s");
    v("queue_capacity", queue_capacity,
      "frames buffered between the reader thread and the graph (more: dropped, counted)")
        .PowerOfTwo()
        .InRange(2, 65536);
    v("poll_period_s", poll_period_s,
      "how often the graph collects the frames read (adds at most this latency)")
        .InRange(1e-5, 0.1);
    v("csv_device_time_column", csv_device_time_column,
      "csv: the first column of each line is the device time, integer ticks");
    v("csv_device_ticks_per_s", csv_device_ticks_per_s, "csv: ticks per second of that column")
        .Positive();
    v("csv_max_line_bytes", csv_max_line_bytes,
      "csv: longer lines are dropped (bad_length) up to the next newline")
        .InRange(16, 1 << 20);
  }

  void Check(ParamCheck& c) const {
    c.Require(rows * cols <= kMaxDecodedTaxels, "cols", cols,
              "rows × cols must be at most " + std::to_string(kMaxDecodedTaxels) + " taxels");
  }
};

}  // namespace vtp::serial
