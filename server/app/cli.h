// The sph-server command line (CLI11). Returns the options, or the exit code for --help and
// for a usage error (CLI11 has printed the message).
#pragma once

#include <variant>

#include "sph/server/server_options.h"

namespace sph::server {

std::variant<ServerOptions, int> parse_command_line(int argc, char** argv);

}  // namespace sph::server
