#pragma once
/// @file
/// MakeFrameDecoder: the decoder of a SerialTactile's `protocol:`.

#include <memory>
#include <string>

#include "stages/serial/frame_decoder.h"
#include "stages/serial/serial_tactile_params.h"

namespace vtp::serial {

/// The decoder for `params.protocol`, configured from `params`; nullptr with `error` set
/// when this build has no decoder for it.
std::unique_ptr<FrameDecoder> MakeFrameDecoder(const SerialTactileParams& params,
                                               std::string& error);

}  // namespace vtp::serial
