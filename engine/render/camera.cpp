#include "engine/render/camera.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>

namespace tactile::render {

namespace {
constexpr float kMaxPitch = 1.48f; // about 85 degrees
}

glm::vec3 OrbitCamera::back() const {
  return {std::cos(pitch) * std::sin(yaw), std::sin(pitch), std::cos(pitch) * std::cos(yaw)};
}

glm::vec3 OrbitCamera::eye() const {
  return target + distance * back();
}

glm::mat4 OrbitCamera::view() const {
  return glm::lookAt(eye(), target, glm::vec3(0.0f, 1.0f, 0.0f));
}

glm::mat4 OrbitCamera::projection(float aspect) const {
  float r = std::max(scene_radius, 1e-3f);
  float near_plane = std::max(distance * 0.02f, std::max(1e-3f, distance - 8.0f * r) * 0.5f);
  float far_plane = distance + 40.0f * r;
  return glm::perspective(fov_y, std::max(aspect, 1e-3f), near_plane, far_plane);
}

void OrbitCamera::orbit(float dyaw, float dpitch) {
  yaw += dyaw;
  pitch = std::clamp(pitch + dpitch, -kMaxPitch, kMaxPitch);
}

void OrbitCamera::pan(float dx_px, float dy_px, float viewport_height) {
  if (viewport_height <= 0) return;
  float units_per_px = 2.0f * distance * std::tan(fov_y * 0.5f) / viewport_height;
  glm::vec3 b = back();
  glm::vec3 right = glm::normalize(glm::cross(glm::vec3(0, 1, 0), b));
  if (!std::isfinite(right.x)) right = {1, 0, 0};
  glm::vec3 up = glm::cross(b, right);
  target += (-dx_px * right + dy_px * up) * units_per_px;
}

void OrbitCamera::zoom(float factor) {
  if (!(factor > 0)) return;
  float r = std::max(scene_radius, 1e-3f);
  distance = std::clamp(distance * factor, 0.05f * r, 200.0f * r);
}

void OrbitCamera::preset(CameraPreset p) {
  switch (p) {
  case CameraPreset::Front:
    yaw = front_yaw;
    pitch = 0.14f;
    break;
  case CameraPreset::Side:
    yaw = front_yaw + 1.5707963f;
    pitch = 0.14f;
    break;
  case CameraPreset::Back:
    yaw = front_yaw + 3.1415927f;
    pitch = 0.14f;
    break;
  case CameraPreset::Top:
    yaw = front_yaw;
    pitch = kMaxPitch;
    break;
  }
}

void OrbitCamera::frame(const Bounds& box, float aspect, float margin) {
  if (box.empty()) return;
  target = box.center();
  glm::vec3 half = box.size() * 0.5f;
  scene_radius = std::max(glm::length(half), 1e-3f);
  glm::vec3 b = back();
  glm::vec3 right = glm::normalize(glm::cross(glm::vec3(0, 1, 0), b));
  if (!std::isfinite(right.x)) right = {1, 0, 0};
  glm::vec3 up = glm::cross(b, right);
  float ty = std::tan(fov_y * 0.5f) * (1.0f - margin);
  float tx = ty * std::max(aspect, 1e-3f);
  // For each corner (relative to the target): along-view offset z (towards the eye), lateral x, y.
  // The corner fits when |x| <= (d - z) tx and |y| <= (d - z) ty.
  float d = 0.0f;
  for (int i = 0; i < 8; ++i) {
    glm::vec3 c(i & 1 ? half.x : -half.x, i & 2 ? half.y : -half.y, i & 4 ? half.z : -half.z);
    float z = glm::dot(c, b), x = glm::dot(c, right), y = glm::dot(c, up);
    d = std::max(d, z + std::abs(x) / tx);
    d = std::max(d, z + std::abs(y) / ty);
  }
  distance = std::max(d, 1e-3f);
}

void OrbitCamera::frame_below(const Bounds& box, float width, float height, float top_px,
                              float margin) {
  if (box.empty() || width <= 0 || height <= 0) return;
  const float free_h = std::max(height - std::max(top_px, 0.0f), 0.3f * height);
  const float t = std::tan(fov_y * 0.5f);
  OrbitCamera sub = *this;
  sub.fov_y = 2.0f * std::atan(t * free_h / height);
  sub.frame(box, width / free_h, margin);
  target = sub.target;
  distance = sub.distance;
  scene_radius = sub.scene_radius;
  // Move the view up so the box centre lands in the middle of the free rows.
  glm::vec3 b = back();
  glm::vec3 right = glm::normalize(glm::cross(glm::vec3(0, 1, 0), b));
  if (!std::isfinite(right.x)) right = {1, 0, 0};
  glm::vec3 up = glm::cross(b, right);
  target += up * ((height - free_h) / height * distance * t);
}

bool project_to_pixels(const glm::mat4& view_proj, const glm::vec3& p, float w, float h,
                       glm::vec2& out_px) {
  glm::vec4 c = view_proj * glm::vec4(p, 1.0f);
  if (c.w <= 1e-6f) return false;
  glm::vec2 ndc(c.x / c.w, c.y / c.w);
  out_px = {(ndc.x * 0.5f + 0.5f) * w, (0.5f - ndc.y * 0.5f) * h};
  return true;
}

} // namespace tactile::render
