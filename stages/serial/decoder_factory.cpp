#include "stages/serial/decoder_factory.h"

#include <sstream>
#include <stdexcept>

#include "pipeline/config_error.h"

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
  try {
    if (params.protocol == "dsacon32m") {
      return std::make_unique<Dsacon32mDecoder>(DsaconConfigOf(params));
    }
    if (params.protocol == "framed") return std::make_unique<FramedDecoder>(FramedLayoutOf(params));
  } catch (const ConfigError& e) {
    error = e.what();
    return nullptr;
  } catch (const std::invalid_argument& e) {
    error = e.what();
    return nullptr;
  }
  error = "protocol " + params.protocol + ": unknown (dsacon32m, framed or csv)";
  return nullptr;
}

Dsacon32mConfig DsaconConfigOf(const SerialTactileParams& p) {
  Dsacon32mConfig config;
  config.rle = p.dsacon_rle;
  config.framerate = static_cast<std::uint16_t>(p.dsacon_framerate);
  config.matrices.clear();
  if (p.dsacon_matrices.empty()) {
    config.matrices.push_back({p.rows, p.cols});
  } else {
    std::istringstream in(p.dsacon_matrices);
    for (std::string item; in >> item;) {
      DsaconMatrixSize m;
      char x = 0;
      std::istringstream one(item);
      if (!(one >> m.rows >> x >> m.cols) || (x != 'x' && x != 'X') || !one.eof()) {
        throw ConfigError("dsacon_matrices",
                          "dsacon_matrices: \"" + item + "\" is not ROWSxCOLS (e.g. 14x6)");
      }
      config.matrices.push_back(m);
    }
  }
  if (const std::string why = config.Check(); !why.empty()) {
    throw ConfigError("dsacon_matrices", "dsacon_matrices: " + why);
  }
  return config;
}

FramedLayout FramedLayoutOf(const SerialTactileParams& p) {
  FramedLayout layout;
  if (!ParseHexBytes(p.framed_sync, &layout.sync)) {
    throw ConfigError("framed_sync", "framed_sync: \"" + p.framed_sync + "\" is not hex bytes");
  }
  ParseFramedInt(p.framed_sequence, &layout.sequence);
  ParseFramedInt(p.framed_timestamp, &layout.timestamp);
  ParseFramedInt(p.framed_count, &layout.count);
  ParseFramedSample(p.framed_sample, &layout.sample);
  ParseFramedCrc(p.framed_crc, &layout.crc);
  layout.ticks_per_s = p.framed_ticks_per_s;
  layout.rows = p.rows;
  layout.cols = p.cols;
  layout.big_endian = p.framed_endian == "big";
  layout.crc_covers_sync = p.framed_crc_covers_sync;
  if (const std::string why = layout.Check(); !why.empty()) {
    throw ConfigError("framed_sync", "framed layout: " + why);
  }
  return layout;
}

void SerialTactileParams::Check(ParamCheck& c) const {
  c.Require(rows * cols <= kMaxDecodedTaxels, "cols", cols,
            "rows × cols must be at most " + std::to_string(kMaxDecodedTaxels) + " taxels");
  if (protocol == "dsacon32m") c.Parses([this] { DsaconConfigOf(*this); });
  if (protocol == "framed") c.Parses([this] { FramedLayoutOf(*this); });
}

}  // namespace vtp::serial
