// libFuzzer target: scene JSON as sph::parse_scene reads it (a scene file, or the inline JSON
// of a LoadScene from any client). parse_scene also seeds the scene once, under the core's cap
// (kMaxSceneParticles, checked on an estimate before anything is allocated), so no input can
// make it allocate more than a few million particles.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "sph/scene.h"

namespace {
size_t sink = 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  sph::Result<sph::Scene> scene = sph::parse_scene(text, "<fuzz>");
  if (!scene) {
    sink += scene.error().message.size();
    return 0;
  }
  sink += scene.value().blocks.size() + scene.value().obstacles.size();
  return 0;
}
