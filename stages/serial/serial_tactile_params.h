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
  bool clock_sync = true;
  // protocol csv
  bool csv_device_time_column = false;
  double csv_device_ticks_per_s = 1e6;
  int csv_max_line_bytes = 65536;
  // protocol dsacon32m
  std::string dsacon_matrices;  // "" = one matrix of rows × cols
  bool dsacon_rle = true;
  int dsacon_framerate = 1;
  // protocol framed
  std::string framed_sync = "A5 5A";
  std::string framed_sequence = "none";
  std::string framed_timestamp = "none";
  double framed_ticks_per_s = 1e6;
  std::string framed_count = "none";
  std::string framed_sample = "u16";
  std::string framed_endian = "little";
  std::string framed_crc = "none";
  bool framed_crc_covers_sync = false;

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
      "the fallback period at which the graph collects the frames read (each read that "
      "queues frames also asks for an immediate Process, waking a parked group)")
        .InRange(1e-5, 0.1);
    v("clock_sync", clock_sync,
      "map the device's own timestamps to host time (pipeline/device_clock_sync.h), so a "
      "frame's origin is when it was sampled; false, or no device time: when it was read");
    v("csv_device_time_column", csv_device_time_column,
      "csv: the first column of each line is the device time, integer ticks");
    v("csv_device_ticks_per_s", csv_device_ticks_per_s, "csv: ticks per second of that column")
        .Positive();
    v("csv_max_line_bytes", csv_max_line_bytes,
      "csv: longer lines are dropped (bad_length) up to the next newline")
        .InRange(16, 1 << 20);
    v("dsacon_matrices", dsacon_matrices,
      "dsacon32m: the controller's matrices in its order, \"ROWSxCOLS ...\" (the SDH-2: "
      "\"14x6 13x6 14x6 13x6 14x6 13x6\"); empty: one matrix of rows × cols");
    v("dsacon_rle", dsacon_rle, "dsacon32m: ask for run-length encoded frames");
    v("dsacon_framerate", dsacon_framerate,
      "dsacon32m: the push mode's frame rate setting (1 or more: as fast as it can)")
        .InRange(1, 65535);
    v("framed_sync", framed_sync, "framed: the sync bytes in hex, e.g. \"A5 5A\" (1 to 8)");
    v("framed_sequence", framed_sequence, "framed: the frame counter field")
        .OneOf({"none", "u8", "u16", "u32"});
    v("framed_timestamp", framed_timestamp, "framed: the device time field")
        .OneOf({"none", "u32", "u64"});
    v("framed_ticks_per_s", framed_ticks_per_s, "framed: ticks per second of that field")
        .Positive();
    v("framed_count", framed_count, "framed: a taxel count field before the samples")
        .OneOf({"none", "u8", "u16"});
    v("framed_sample", framed_sample,
      "framed: sample type: u8, u12 (two samples in 3 bytes), u16, i16 or f32")
        .OneOf({"u8", "u12", "u16", "i16", "f32"});
    v("framed_endian", framed_endian, "framed: byte order of every field").OneOf({"little", "big"});
    v("framed_crc", framed_crc,
      "framed: checksum after the samples: none, crc16 (CCITT-FALSE) or crc32c")
        .OneOf({"none", "crc16", "crc32c"});
    v("framed_crc_covers_sync", framed_crc_covers_sync,
      "framed: the checksum covers the sync bytes too (else it starts after them)");
  }

  /// rows × cols fits a frame; the protocol's own settings build a valid decoder
  /// (decoder_factory.cpp).
  void Check(ParamCheck& c) const;
};

}  // namespace vtp::serial
