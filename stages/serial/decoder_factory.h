#pragma once
/// @file
/// MakeFrameDecoder: the decoder of a SerialTactile's `protocol:`.

#include <memory>
#include <string>

#include "stages/serial/dsacon32m_decoder.h"
#include "stages/serial/frame_decoder.h"
#include "stages/serial/framed_decoder.h"
#include "stages/serial/serial_tactile_params.h"

namespace vtp::serial {

/// The decoder for `params.protocol`, configured from `params`; nullptr with `error` set
/// when this build has no decoder for it.
std::unique_ptr<FrameDecoder> MakeFrameDecoder(const SerialTactileParams& params,
                                               std::string& error);

/// The dsacon32m decoder's configuration from the parameters; throws ConfigError naming
/// the parameter (dsacon_matrices) when it is not valid.
Dsacon32mConfig DsaconConfigOf(const SerialTactileParams& params);
/// The framed decoder's layout from the parameters; throws ConfigError naming the
/// parameter when it is not valid.
FramedLayout FramedLayoutOf(const SerialTactileParams& params);

}  // namespace vtp::serial
