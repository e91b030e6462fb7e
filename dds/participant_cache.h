#pragma once
/// @file
/// One Participant per (domain id, transport, security files) per process, shared by every
/// DDS stage, subscriber and tool of that process and reference counted: a graph with ten
/// publishers on one domain makes one DomainParticipant (one discovery, one set of
/// transport threads and shared-memory segments), and the participant goes away when its
/// last user releases it.
///
/// ```cpp
/// std::shared_ptr<vtp::dds::Participant> p =
///     vtp::dds::SharedParticipant({.domain_id = 7, .transport = vtp::dds::Transport::kShm});
/// vtp::dds::BytesWriter writer(*p, "vtp/left/contacts", "vtp::ContactSet", qos);
/// ```
///
/// Keep the shared_ptr for as long as any writer or reader made from it lives (declare
/// it before them, so that it is destroyed after them).

#include <memory>

#include "dds/participant.h"

namespace vtp::dds {

/// The process's participant for (ResolveDomainId(options.domain_id), options.transport,
/// options.security, options.discovery), created on first use. `options.name` is used only
/// by the call that creates it. Thread safe. Throws as the Participant constructor does
/// (ConfigError for a bad domain id or security file).
std::shared_ptr<Participant> SharedParticipant(const ParticipantOptions& options = {});

/// Participants currently alive in the cache (for tests and diagnostics).
int SharedParticipantCount();

}  // namespace vtp::dds
