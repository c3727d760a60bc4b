// The domain box as a wireframe, and an optional grid on its floor (the face gravity points at
// by default, y = min).
#pragma once

#include <glad/gl.h>
#include <filesystem>
#include <glm/glm.hpp>
#include <memory>

#include "shader.h"

namespace sph::viewer {

class BoxRenderer {
 public:
  static std::unique_ptr<BoxRenderer> create(const std::filesystem::path& shader_dir);
  ~BoxRenderer();
  BoxRenderer(const BoxRenderer&) = delete;
  BoxRenderer& operator=(const BoxRenderer&) = delete;

  // Rebuilds the lines only when the box changed.
  void set_box(const glm::vec3& box_min, const glm::vec3& box_max);
  void draw(const glm::mat4& view_proj, bool floor) const;

 private:
  explicit BoxRenderer(ShaderProgram program);

  ShaderProgram program_;
  GLuint vao_ = 0, vbo_ = 0;
  glm::vec3 min_{0.0f}, max_{0.0f};
  GLsizei box_vertices_ = 0, floor_vertices_ = 0;
};

}  // namespace sph::viewer
