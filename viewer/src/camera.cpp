#include "camera.h"

#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

namespace sph::viewer {

void Camera::set_angles(float yaw_deg, float pitch_deg) {
  default_yaw_ = glm::radians(yaw_deg);
  default_pitch_ = glm::radians(pitch_deg);
  yaw_ = default_yaw_;
  pitch_ = default_pitch_;
}

void Camera::frame(const glm::vec3& box_min, const glm::vec3& box_max) {
  box_min_ = box_min;
  box_max_ = box_max;
  target_ = 0.5f * (box_min + box_max);
  scene_radius_ = std::max(0.5f * glm::length(box_max - box_min), 1e-3f);
  yaw_ = default_yaw_;
  pitch_ = default_pitch_;
  // the bounding sphere must fit the narrower of the two fields of view
  const float half_fov =
      0.5f * std::min(fov_y_, 2.0f * std::atan(std::tan(0.5f * fov_y_) * aspect_));
  distance_ = scene_radius_ / std::sin(half_fov) * 1.02f;
}

void Camera::orbit(glm::vec2 d) {
  yaw_ -= d.x * 0.008f;
  pitch_ = std::clamp(pitch_ + d.y * 0.008f, glm::radians(-89.0f), glm::radians(89.0f));
}

void Camera::pan(glm::vec2 d, float window_height_px) {
  // one pixel moves the target by the size a pixel covers at the target's depth
  const float per_px =
      2.0f * distance_ * std::tan(0.5f * fov_y_) / std::max(window_height_px, 1.0f);
  const glm::mat4 v = view();
  const glm::vec3 right(v[0][0], v[1][0], v[2][0]);
  const glm::vec3 up(v[0][1], v[1][1], v[2][1]);
  target_ += (-d.x * right + d.y * up) * per_px;
}

void Camera::zoom(float steps) {
  distance_ =
      std::clamp(distance_ * std::pow(0.9f, steps), 0.01f * scene_radius_, 50.0f * scene_radius_);
}

glm::vec3 Camera::eye() const {
  const glm::vec3 dir(std::cos(pitch_) * std::sin(yaw_), std::sin(pitch_),
                      std::cos(pitch_) * std::cos(yaw_));
  return target_ + distance_ * dir;
}

glm::mat4 Camera::view() const {
  return glm::lookAt(eye(), target_, glm::vec3(0, 1, 0));
}

glm::mat4 Camera::projection() const {
  // near/far bracket the scene's bounding sphere around the current distance
  const float near_z = std::max(distance_ - 2.0f * scene_radius_, 0.002f * scene_radius_);
  const float far_z = distance_ + 4.0f * scene_radius_;
  return glm::perspective(fov_y_, aspect_, near_z, far_z);
}

}  // namespace sph::viewer
