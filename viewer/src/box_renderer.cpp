#include "box_renderer.h"

#include <vector>

namespace sph::viewer {
namespace {

struct LineVertex {
  glm::vec3 position;
  glm::vec4 color;
};  // 28 bytes

}  // namespace

std::unique_ptr<BoxRenderer> BoxRenderer::create(const std::filesystem::path& dir) {
  std::optional<ShaderProgram> program = ShaderProgram::load(dir, "lines.vert", "lines.frag");
  if (!program) return nullptr;
  return std::unique_ptr<BoxRenderer>(new BoxRenderer(std::move(*program)));
}

BoxRenderer::BoxRenderer(ShaderProgram program) : program_(std::move(program)) {
  glGenVertexArrays(1, &vao_);
  glGenBuffers(1, &vbo_);
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(LineVertex), nullptr);
  glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, sizeof(LineVertex),
                        reinterpret_cast<const void*>(offsetof(LineVertex, color)));
  glEnableVertexAttribArray(0);
  glEnableVertexAttribArray(1);
  glBindVertexArray(0);
}

BoxRenderer::~BoxRenderer() {
  glDeleteBuffers(1, &vbo_);
  glDeleteVertexArrays(1, &vao_);
}

void BoxRenderer::set_box(const glm::vec3& lo, const glm::vec3& hi) {
  if (lo == min_ && hi == max_ && box_vertices_ > 0) return;
  min_ = lo;
  max_ = hi;
  std::vector<LineVertex> v;
  const glm::vec4 edge(0.85f, 0.87f, 0.92f, 1.0f);
  // the 12 edges: for each axis, the 4 edges parallel to it
  for (int axis = 0; axis < 3; ++axis) {
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    for (int corner = 0; corner < 4; ++corner) {
      glm::vec3 p = lo, q = lo;
      p[a] = q[a] = (corner & 1) ? hi[a] : lo[a];
      p[b] = q[b] = (corner & 2) ? hi[b] : lo[b];
      q[axis] = hi[axis];
      v.push_back({p, edge});
      v.push_back({q, edge});
    }
  }
  box_vertices_ = static_cast<GLsizei>(v.size());
  // floor grid: 10 x 10 cells on y = min
  const glm::vec4 grid(0.45f, 0.47f, 0.52f, 1.0f);
  constexpr int kCells = 10;
  for (int i = 1; i < kCells; ++i) {
    const float s = static_cast<float>(i) / kCells;
    const float x = glm::mix(lo.x, hi.x, s), z = glm::mix(lo.z, hi.z, s);
    v.push_back({{x, lo.y, lo.z}, grid});
    v.push_back({{x, lo.y, hi.z}, grid});
    v.push_back({{lo.x, lo.y, z}, grid});
    v.push_back({{hi.x, lo.y, z}, grid});
  }
  floor_vertices_ = static_cast<GLsizei>(v.size()) - box_vertices_;
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(LineVertex)), v.data(),
               GL_STATIC_DRAW);
}

void BoxRenderer::draw(const glm::mat4& view_proj, bool floor) const {
  if (box_vertices_ == 0) return;
  program_.use();
  program_.set("u_view_proj", view_proj);
  glBindVertexArray(vao_);
  glDrawArrays(GL_LINES, 0, box_vertices_ + (floor ? floor_vertices_ : 0));
  glBindVertexArray(0);
}

}  // namespace sph::viewer
