// The sph-server command line (CLI11). Returns the options, or the exit code: 0 after --help,
// 2 after a usage error (one line on stderr has said what and why).
#pragma once

#include <variant>

#include "sph/server/server_options.h"

namespace sph::server {

std::variant<ServerOptions, int> parse_command_line(int argc, char** argv);

}  // namespace sph::server
