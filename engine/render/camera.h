// The orbit camera shared by the viewer (mouse orbit/pan/zoom) and the offscreen render
// (front/side presets, a turntable orbit): a target point, yaw/pitch angles and a distance.
// Pure CPU math (GLM), testable without GL.
//
// Conventions: +Y up; yaw 0 puts the camera on +Z looking towards -Z, i.e. facing a glTF
// character (which faces +Z); yaw 90 degrees puts it on +X (the character's left side);
// positive pitch looks down from above.
#pragma once

#include "engine/render/bounds.h"

#include <glm/glm.hpp>

namespace tactile::render {

enum class CameraPreset { Front, Side, Back, Top };

struct OrbitCamera {
  glm::vec3 target{0.0f, 1.0f, 0.0f};
  float yaw = 0.0f;          ///< radians about +Y
  float pitch = 0.14f;       ///< radians, clamped to about +-85 degrees
  float distance = 4.0f;     ///< from target to eye, > 0
  float fov_y = 0.6f;        ///< vertical field of view, radians
  float scene_radius = 2.0f; ///< sets the near/far planes (frame() updates it)
  /// The presets' reference: Front looks at a character facing this yaw (0: facing +Z).
  float front_yaw = 0.0f;

  glm::vec3 eye() const;
  /// Unit vector from the target towards the eye.
  glm::vec3 back() const;
  glm::mat4 view() const;
  /// aspect = width / height of the viewport (> 0).
  glm::mat4 projection(float aspect) const;
  glm::mat4 view_projection(float aspect) const { return projection(aspect) * view(); }

  /// Mouse orbit: angles in radians; pitch is clamped.
  void orbit(float dyaw, float dpitch);
  /// Mouse pan by a pixel delta in a viewport of `viewport_height` pixels: the target moves in
  /// the view plane so that the point under the cursor follows it.
  void pan(float dx_px, float dy_px, float viewport_height);
  /// Multiplies the distance by `factor` (< 1 zooms in); clamped to a sane range.
  void zoom(float factor);
  /// Sets yaw/pitch for a preset view (relative to front_yaw); keeps target and distance.
  void preset(CameraPreset p);
  /// Keeps yaw/pitch and fov; moves the target to the box centre and sets the distance so that
  /// all eight corners project inside the viewport with `margin` (fraction of the half-size
  /// left free on each side). No-op for an empty box.
  void frame(const Bounds& box, float aspect, float margin = 0.08f);
  /// As frame(), for a viewport of width x height pixels whose top `top_px` rows are taken by
  /// labels: the box is fitted into the rows below them.
  void frame_below(const Bounds& box, float width, float height, float top_px,
                   float margin = 0.08f);
};

/// Projects a world point with a view-projection matrix to pixel coordinates in a viewport of
/// w x h pixels (origin top-left, y down). Returns false when the point is behind the camera.
bool project_to_pixels(const glm::mat4& view_proj, const glm::vec3& p, float w, float h,
                       glm::vec2& out_px);

} // namespace tactile::render
