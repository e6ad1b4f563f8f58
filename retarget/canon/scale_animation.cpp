#include "retarget/canon/scale_animation.h"

#include <algorithm>

namespace tactile {
namespace {

bool collapsed(const Vec3& scale, const Vec3& rest, float below) {
  const float ref = rest.cwiseAbs().maxCoeff();
  return scale.cwiseAbs().minCoeff() < below * ref;
}

} // namespace

CollapsedScales find_collapsed_scales(const Skeleton& s, const Motion& m, float below) {
  CollapsedScales c;
  if (m.scales.empty()) return c;
  std::vector<char> joint_collapses(m.joints, 0);
  for (int f = 0; f < m.frames; ++f) {
    bool frame_collapses = false;
    for (int j = 0; j < m.joints; ++j)
      if (collapsed(m.scale(f, j), s.rest[j].scale, below)) {
        joint_collapses[j] = 1;
        frame_collapses = true;
      }
    c.frames += frame_collapses ? 1 : 0;
  }
  for (int j = 0; j < m.joints; ++j)
    if (joint_collapses[j]) c.joints.push_back(j);
  return c;
}

Motion restore_collapsed_scales(const Skeleton& s, const Motion& m, float below) {
  Motion out = m;
  for (int f = 0; f < out.frames && !out.scales.empty(); ++f)
    for (int j = 0; j < out.joints; ++j) {
      Vec3& scale = out.scales[size_t(f) * out.joints + j];
      if (collapsed(scale, s.rest[j].scale, below)) scale = s.rest[j].scale;
    }
  return out;
}

std::string describe(const Skeleton& s, const Motion& m, const CollapsedScales& c) {
  std::string names;
  const size_t shown = std::min<size_t>(c.joints.size(), 4);
  for (size_t i = 0; i < shown; ++i)
    names += (i ? ", " : "") + s.names[c.joints[i]];
  if (c.joints.size() > shown) names += " and " + std::to_string(c.joints.size() - shown) + " more";
  const std::string clip = m.name.empty() ? std::string("the clip") : "clip '" + m.name + "'";
  return clip + " scales " + names + " to about 0 (hiding it) in " + std::to_string(c.frames) +
         " of " + std::to_string(m.frames) +
         " frames; retargeting transfers no scale, so those frames are read at rest scale";
}

Motion read_without_collapsed_scales(const Skeleton& s, const Motion& m, const std::string& path,
                                     std::vector<std::string>& warnings) {
  const CollapsedScales c = find_collapsed_scales(s, m);
  if (!c.any()) return m;
  warnings.push_back(path + ": " + describe(s, m, c));
  return restore_collapsed_scales(s, m);
}

} // namespace tactile
