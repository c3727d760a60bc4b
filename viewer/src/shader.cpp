#include "shader.h"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <glm/gtc/type_ptr.hpp>
#include <sstream>
#include <vector>

namespace sph::viewer {
namespace {

std::filesystem::path exe_dir() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path(".") : p.parent_path();
}

std::optional<std::string> read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string info_log(GLuint id, bool program) {
  GLint len = 0;
  program ? glGetProgramiv(id, GL_INFO_LOG_LENGTH, &len)
          : glGetShaderiv(id, GL_INFO_LOG_LENGTH, &len);
  std::vector<char> log(static_cast<size_t>(std::max(len, 1)));
  program ? glGetProgramInfoLog(id, len, nullptr, log.data())
          : glGetShaderInfoLog(id, len, nullptr, log.data());
  return std::string(log.data());
}

GLuint compile(const std::filesystem::path& path, GLenum type) {
  const std::optional<std::string> src = read_file(path);
  if (!src) {
    std::fprintf(stderr, "sph-viewer: cannot read shader %s\n", path.c_str());
    return 0;
  }
  const GLuint id = glCreateShader(type);
  const char* text = src->c_str();
  glShaderSource(id, 1, &text, nullptr);
  glCompileShader(id);
  GLint ok = 0;
  glGetShaderiv(id, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    std::fprintf(stderr, "sph-viewer: %s: compile error:\n%s\n", path.c_str(),
                 info_log(id, false).c_str());
    glDeleteShader(id);
    return 0;
  }
  return id;
}

}  // namespace

std::filesystem::path find_shader_dir(const std::string& override_dir) {
  if (!override_dir.empty()) return override_dir;
  const std::filesystem::path candidates[] = {
      exe_dir() / "shaders", exe_dir() / "../share/sph/shaders", SPH_VIEWER_SOURCE_SHADER_DIR};
  for (const auto& c : candidates)
    if (std::filesystem::exists(c / "particles.vert")) return c;
  return candidates[0];
}

ShaderProgram::~ShaderProgram() {
  if (id_) glDeleteProgram(id_);
}

ShaderProgram& ShaderProgram::operator=(ShaderProgram&& o) noexcept {
  if (this != &o) {
    if (id_) glDeleteProgram(id_);
    id_ = o.id_;
    o.id_ = 0;
  }
  return *this;
}

std::optional<ShaderProgram> ShaderProgram::load(const std::filesystem::path& dir, const char* vert,
                                                 const char* frag) {
  const GLuint vs = compile(dir / vert, GL_VERTEX_SHADER);
  const GLuint fs = vs ? compile(dir / frag, GL_FRAGMENT_SHADER) : 0;
  if (!vs || !fs) {
    if (vs) glDeleteShader(vs);
    return std::nullopt;
  }
  const GLuint id = glCreateProgram();
  glAttachShader(id, vs);
  glAttachShader(id, fs);
  glLinkProgram(id);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(id, GL_LINK_STATUS, &ok);
  if (!ok) {
    std::fprintf(stderr, "sph-viewer: linking %s + %s (in %s) failed:\n%s\n", vert, frag,
                 dir.c_str(), info_log(id, true).c_str());
    glDeleteProgram(id);
    return std::nullopt;
  }
  return ShaderProgram(id);
}

void ShaderProgram::set(const char* name, const glm::vec2& v) const {
  glUniform2fv(uniform(name), 1, glm::value_ptr(v));
}
void ShaderProgram::set(const char* name, const glm::vec3& v) const {
  glUniform3fv(uniform(name), 1, glm::value_ptr(v));
}
void ShaderProgram::set(const char* name, const glm::vec4& v) const {
  glUniform4fv(uniform(name), 1, glm::value_ptr(v));
}
void ShaderProgram::set(const char* name, const glm::mat4& m) const {
  glUniformMatrix4fv(uniform(name), 1, GL_FALSE, glm::value_ptr(m));
}

}  // namespace sph::viewer
