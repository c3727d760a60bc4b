#include "sph/scene_files.h"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace sph {

std::filesystem::path default_scene_dir() {
  if (const char* env = std::getenv("SPH_SCENE_DIR"); env != nullptr && *env != '\0') {
    return env;
  }
  return SPH_SCENE_DIR_DEFAULT;
}

Result<Scene> load_scene_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return Error{ErrorCode::kSceneError, "cannot open scene file '" + path.string() + "'", ""};
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    return Error{ErrorCode::kSceneError, "cannot read scene file '" + path.string() + "'", ""};
  }
  return parse_scene(text.str(), path.string());
}

Result<Scene> load_scene(std::string_view name_or_path, const std::filesystem::path& dir) {
  const std::string s(name_or_path);
  const bool is_path = s.find('/') != std::string::npos ||
                       (s.size() > 5 && s.compare(s.size() - 5, 5, ".json") == 0);
  if (is_path) return load_scene_file(s);
  if (s.empty() || s.find("..") != std::string::npos) {
    return Error{ErrorCode::kSceneError, "invalid scene name '" + s + "'", ""};
  }
  const std::filesystem::path path = dir / (s + ".json");
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    return Error{ErrorCode::kSceneError,
                 "no scene named '" + s + "' (looked for '" + path.string() + "')", ""};
  }
  return load_scene_file(path);
}

std::vector<std::string> list_scenes(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    if (entry.is_regular_file() && entry.path().extension() == ".json") {
      names.push_back(entry.path().stem().string());
    }
  }
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace sph
