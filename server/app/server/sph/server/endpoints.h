// The endpoints the server actually bound (a wildcard port resolved), reported in Hello.
#pragma once

#include <string>

namespace sph::server {

struct Endpoints {
  std::string frames, events, control;
};

}  // namespace sph::server
