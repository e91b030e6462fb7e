#pragma once
/// @file
/// `vtpipe security init DIR --participants a,b [--topics t1,t2] [--grant NAME=t3,t4]
/// [--days N] [--force]`: a development PKI for DDS Security made with the `openssl`
/// command (security_command.cpp, docs/security.md): an identity CA and a permissions CA
/// (ECDSA P-256), a certificate and key per participant, the governance document and a
/// permissions document per participant, both S/MIME-signed by the permissions CA. Prints
/// the `security:` section of each participant.

#include <CLI/CLI.hpp>

#include "apps/vtpipe/command_list.h"

namespace vtp::cli {

/// Adds `security` with its subcommand `init`.
void RegisterSecurityCommand(CLI::App& app, CommandList& commands);

}  // namespace vtp::cli
