#pragma once
/// @file
/// The tactile payloads (stages/tactile/tactile_frame.h) to and from their protobuf
/// messages (schemas/vtp/tactile.proto).
///
/// ToProto sets every field except `header` (the wire adapter fills that from the
/// Message envelope), so a reused proto object holds no stale data and keeps the
/// capacity of its repeated fields. FromProto checks the message against the in-process
/// limits first and returns false — with the reason in `why` when given, and `out`
/// untouched — rather than ever writing past a fixed array; on success, entries past the
/// message's count are reset to their defaults.

#include <string>

#include "stages/tactile/tactile_frame.h"
#include "vtp/tactile.pb.h"

namespace vtp {

/// Values may be NaN (a dead taxel is bad runtime data the stages count and skip);
/// pitch_m and radius_m must be finite and >= 0; rows * cols <= kMaxTaxels and
/// values_size == rows * cols.
void ToProto(const TactileFrame& in, v1::TactileFrame* out);
bool FromProto(const v1::TactileFrame& in, TactileFrame* out, std::string* why = nullptr);

/// At most ContactSet::kMaxContacts contacts; every number finite, taxels >= 0.
void ToProto(const ContactSet& in, v1::ContactSet* out);
bool FromProto(const v1::ContactSet& in, ContactSet* out, std::string* why = nullptr);

/// At most ContactTruth::kMaxContacts contacts; every number finite.
void ToProto(const ContactTruth& in, v1::ContactTruth* out);
bool FromProto(const v1::ContactTruth& in, ContactTruth* out, std::string* why = nullptr);

/// A known kind; flags only the five TactileFlag bits; force finite.
void ToProto(const TactileEvent& in, v1::TactileEvent* out);
bool FromProto(const v1::TactileEvent& in, TactileEvent* out, std::string* why = nullptr);

}  // namespace vtp
