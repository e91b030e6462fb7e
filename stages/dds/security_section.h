#pragma once
/// @file
/// The graph file's `security:` section: the DDS Security files (dds/security.h,
/// docs/security.md) for every DdsPublish and DdsSubscribe of the graph, those written
/// in `stages:` and those the `publish:` section makes. It is checked when the graph
/// loads (a missing, unreadable, expired or mismatched file is reported at its key, naming
/// the file), then copied into each such stage's `security_*` parameters; a stage that
/// sets any `security_*` parameter itself keeps its own.
///
///   security:
///     identity_ca: pki/identity_ca.pem
///     certificate: pki/participants/robot/cert.pem
///     private_key: pki/participants/robot/key.pem
///     permissions_ca: pki/permissions_ca.pem
///     governance: pki/governance.p7s
///     permissions: pki/participants/robot/permissions.p7s
///
/// `vtpipe security init` prints this section for each participant it makes.

#include "pipeline/graph_section.h"

namespace vtp::io {

/// Register after every section that makes DDS stages (it sees the stages made before it).
GraphSection SecuritySection();

}  // namespace vtp::io
