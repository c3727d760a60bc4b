// Scene files on disk: the thin I/O layer over the core's parse_scene(). Used by the server,
// the demo, the tests and the benchmarks, so all of them load the same scenes/*.json.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "sph/result.h"
#include "sph/scene.h"

namespace sph {

// The scenes folder: $SPH_SCENE_DIR if set, else the source tree's scenes/ (compiled in).
std::filesystem::path default_scene_dir();

// Reads and parses a scene file. Errors name the file, the field and why (kSceneError).
Result<Scene> load_scene_file(const std::filesystem::path& path);

// A name ("dam_break") is looked up as <dir>/<name>.json; anything with a '/' or ending in
// ".json" is taken as a path.
Result<Scene> load_scene(std::string_view name_or_path,
                         const std::filesystem::path& dir = default_scene_dir());

// Scene names (file stems) in dir, sorted.
std::vector<std::string> list_scenes(const std::filesystem::path& dir = default_scene_dir());

}  // namespace sph
