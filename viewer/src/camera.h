// Orbit camera around a target: yaw/pitch/distance, pan in the view plane, zoom by scroll.
#pragma once

#include <glm/glm.hpp>

namespace sph::viewer {

class Camera {
 public:
  // Looks at the box from the given angles, at a distance that fits the whole box in view.
  void frame(const glm::vec3& box_min, const glm::vec3& box_max);
  void set_angles(float yaw_deg, float pitch_deg);
  void reset() { frame(box_min_, box_max_); }

  // Drags in window pixels (not framebuffer pixels, so HiDPI scaling does not change speed).
  void orbit(glm::vec2 delta_px);
  void pan(glm::vec2 delta_px, float window_height_px);
  void zoom(float scroll_steps);

  void set_aspect(float aspect) { aspect_ = aspect; }
  glm::mat4 view() const;
  glm::mat4 projection() const;
  float fov_y() const { return fov_y_; }

 private:
  glm::vec3 eye() const;

  glm::vec3 box_min_{-1.0f}, box_max_{1.0f};
  glm::vec3 target_{0.0f};
  float default_yaw_ = glm::radians(35.0f), default_pitch_ = glm::radians(25.0f);
  float yaw_ = default_yaw_, pitch_ = default_pitch_;
  float distance_ = 5.0f;
  float scene_radius_ = 1.0f;
  float aspect_ = 16.0f / 9.0f;
  float fov_y_ = glm::radians(40.0f);
};

}  // namespace sph::viewer
