// SPDX-License-Identifier: Apache-2.0
#pragma once
// The subcommands of `staracc`. Each takes the arguments after its name and returns
// the process exit code: 0 success, 1 a failure (bad file, bad data), 2 bad usage.

#include <span>

namespace staracc::daemon {}

namespace staracc::service {

// The commands are thin: what they run is the daemon's library (lib/daemon).
using namespace staracc::daemon;  // NOLINT(google-build-using-namespace)

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

// The project's version (CMakeLists.txt), for --version and staracc_build_info.
inline constexpr const char* kVersion = STARACC_VERSION;

int analyze_command(std::span<char* const> args);
int simulate_command(std::span<char* const> args);
int ingest_command(std::span<char* const> args);
int process_command(std::span<char* const> args);
int worker_command(std::span<char* const> args);
int migrate_command(std::span<char* const> args);
int serve_command(std::span<char* const> args);
int check_config_command(std::span<char* const> args);
int check_store_command(std::span<char* const> args);

}  // namespace staracc::service
