// GLSL programs read from shader files at run time. A compile or link error prints the file
// name and the driver's log and yields no program.
#pragma once

#include <glad/gl.h>
#include <filesystem>
#include <glm/glm.hpp>
#include <optional>
#include <string>

namespace sph::viewer {

// Where the *.vert/*.frag files are: --shader-dir, else shaders/ next to the binary, else the
// source tree's shaders/.
std::filesystem::path find_shader_dir(const std::string& override_dir);

class ShaderProgram {
 public:
  ShaderProgram() = default;
  ~ShaderProgram();
  ShaderProgram(ShaderProgram&& o) noexcept : id_(o.id_) { o.id_ = 0; }
  ShaderProgram& operator=(ShaderProgram&& o) noexcept;
  ShaderProgram(const ShaderProgram&) = delete;
  ShaderProgram& operator=(const ShaderProgram&) = delete;

  // Compiles dir/<vert> and dir/<frag>, links them; nullopt (after printing why) on failure.
  static std::optional<ShaderProgram> load(const std::filesystem::path& dir, const char* vert,
                                           const char* frag);

  void use() const { glUseProgram(id_); }
  GLint uniform(const char* name) const { return glGetUniformLocation(id_, name); }
  void set(const char* name, float v) const { glUniform1f(uniform(name), v); }
  void set(const char* name, int v) const { glUniform1i(uniform(name), v); }
  void set(const char* name, const glm::vec2& v) const;
  void set(const char* name, const glm::vec3& v) const;
  void set(const char* name, const glm::vec4& v) const;
  void set(const char* name, const glm::mat4& m) const;

 private:
  explicit ShaderProgram(GLuint id) : id_(id) {}
  GLuint id_ = 0;
};

}  // namespace sph::viewer
