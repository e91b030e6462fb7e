#pragma once
/// @file
/// The envelope of a vtp::Message<T> to and from its protobuf Header.

#include <string>

#include "pipeline/message.h"
#include "vtp/header.pb.h"

namespace vtp {

/// Header of `message`; `frame_id` and `source` ("stage.port") name where it belongs.
template <class T>
v1::Header ToProtoHeader(const Message<T>& message, const std::string& frame_id,
                         const std::string& source) {
  v1::Header header;
  header.set_seq(message.seq);
  header.set_stamp_ns(message.stamp_ns);
  header.set_origin_ns(message.origin_ns);
  header.set_frame_id(frame_id);
  header.set_source(source);
  return header;
}

/// Copies the envelope fields of `header` into `message` (the payload is untouched).
template <class T>
void FromProtoHeader(const v1::Header& header, Message<T>& message) {
  message.seq = header.seq();
  message.stamp_ns = header.stamp_ns();
  message.origin_ns = header.origin_ns();
}

}  // namespace vtp
