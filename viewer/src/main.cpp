// sph-viewer: connects to an sph-server (local or remote), draws its frames as lit spheres and
// steers it from a panel. See `sph-viewer --help`.
#include <cstdio>
#include <exception>

#include "app.h"
#include "options.h"

int main(int argc, char** argv) {
  sph::viewer::Options options;
  if (std::optional<int> code = sph::viewer::parse_options(argc, argv, &options)) return *code;
  try {
    sph::viewer::App app(std::move(options));
    return app.run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sph-viewer: %s\n", e.what());
    return 1;
  }
}
