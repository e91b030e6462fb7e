#include "stages/serial/decoder_factory.h"

#include "stages/serial/csv_decoder.h"

namespace vtp::serial {

std::unique_ptr<FrameDecoder> MakeFrameDecoder(const SerialTactileParams& params,
                                               std::string& error) {
  if (params.protocol == "csv") {
    CsvDecoderConfig config;
    config.rows = params.rows;
    config.cols = params.cols;
    config.device_time_column = params.csv_device_time_column;
    config.device_ticks_per_s = params.csv_device_ticks_per_s;
    config.max_line_bytes = params.csv_max_line_bytes;
    return std::make_unique<CsvDecoder>(config);
  }
  // The dsacon32m and framed decoders (stages/serial/dsacon32m_decoder.h,
  // framed_decoder.h) are built on another branch; their cases go here.
  error = "protocol " + params.protocol + ": no decoder in this build (available: csv)";
  return nullptr;
}

}  // namespace vtp::serial
