// How every program of ours ends on a command-line error (README, "Exit codes"): one line on
// stderr saying what and why, and exit code 2; --help prints the help and exits 0. CLI11's own
// codes (105, 109, ...) and its two-line messages are not ours to document.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdio>

namespace sph::runtime {

inline constexpr int kExitUsage = 2;

inline int exit_for_parse_error(const CLI::App& app, const CLI::ParseError& e,
                                const char* program) {
  if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
  std::fprintf(stderr, "%s: error: %s (see --help)\n", program, e.what());
  return kExitUsage;
}

}  // namespace sph::runtime
