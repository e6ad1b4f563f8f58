#include "retarget/contacts/foot_contacts.h"

#include "engine/core/error.h"
#include "engine/core/kinematics.h"

#include <algorithm>
#include <cmath>

namespace tactile {

const char* foot_joint_name(int j) {
  static const char* names[kFootJoints] = {"left_heel", "left_toe", "right_heel", "right_toe"};
  return j >= 0 && j < kFootJoints ? names[j] : "?";
}

void FootContactSettings::validate() const {
  auto bad = [](const std::string& what) { throw Error("foot-contact settings: " + what); };
  if (!(reference_height > 0)) bad("reference_height must be > 0");
  if (!(toe_height >= 0)) bad("toe_height must be >= 0");
  if (!(displacement >= 0)) bad("displacement must be >= 0");
  if (!(reference_fps >= 0)) bad("reference_fps must be >= 0");
  if (window < 1 || window % 2 == 0) bad("window must be odd and >= 1");
}

FootRig foot_rig(const CanonRig& rig) {
  FootRig f;
  f.height = rig.height;
  f.ground = rig.ground;
  for (int side = 0; side < 2; ++side) {
    Canon foot = side ? Canon::RightFoot : Canon::LeftFoot;
    Canon toe = side ? Canon::RightToeBase : Canon::LeftToeBase;
    int jf = rig.joint(foot);
    if (jf < 0)
      throw Error(std::string("foot contacts need the ") + kCanonName[ci(foot)] + " joint");
    int jt = rig.joint(toe) >= 0 ? rig.joint(toe) : jf;
    f.joint[2 * side] = jf;
    f.joint[2 * side + 1] = jt;
    f.rest_height[2 * side] = rig.heel_height[side];
    // CanonRig::toe_height is the toe joint's rest height, or the foot's when there is no toe.
    f.rest_height[2 * side + 1] = rig.toe_height[side];
  }
  return f;
}

int fill_window_frames(const FootContactSettings& settings, float fps) {
  if (settings.reference_fps <= 0 || settings.window <= 1) return settings.window;
  const int half = int(std::lround((settings.window / 2) * double(fps) / settings.reference_fps));
  return 2 * std::max(half, 0) + 1;
}

void window_fill(std::vector<uint8_t>& flags, int window) {
  if (window <= 1 || flags.empty()) return;
  const int n = int(flags.size()), half = window / 2;
  std::vector<uint8_t> raw = flags;
  for (int f = 0; f < n; ++f) {
    if (raw[f]) continue;
    int b = std::max(0, f - half), e = std::min(n - 1, f + half);
    int on = 0;
    for (int k = b; k <= e; ++k)
      on += raw[k] ? 1 : 0;
    if (2 * on > e - b + 1) flags[f] = 1;
  }
}

FootContacts detect_foot_contacts(std::span<const std::array<Vec3, kFootJoints>> positions,
                                  float fps, const FootRig& rig,
                                  const FootContactSettings& settings) {
  settings.validate();
  if (!(fps > 0)) throw Error("foot contacts: frame rate must be > 0");
  if (!(rig.height > 0)) throw Error("foot contacts: character height must be > 0");
  const float scale = rig.height / settings.reference_height;
  const float max_height = settings.toe_height * scale;
  const float max_step = settings.displacement * scale *
                         (settings.reference_fps > 0 ? settings.reference_fps / fps : 1.0f);
  const int window = fill_window_frames(settings, fps);
  const int n = int(positions.size());
  FootContacts out;
  out.flags.assign(n, {0, 0, 0, 0});
  for (int j = 0; j < kFootJoints; ++j) {
    std::vector<uint8_t> raw(n, 0);
    const bool toe = j == int(FootJoint::LeftToe) || j == int(FootJoint::RightToe);
    for (int f = 0; f < n; ++f) {
      float step = 0;
      if (n > 1) {
        int a = f > 0 ? f - 1 : 0, b = f > 0 ? f : 1;
        step = (positions[b][j] - positions[a][j]).norm();
      }
      bool c = step <= max_step;
      if (toe) c = c && positions[f][j].y() - rig.ground - rig.rest_height[j] <= max_height;
      raw[f] = c ? 1 : 0;
    }
    window_fill(raw, window);
    for (int f = 0; f < n; ++f)
      out.flags[f][j] = raw[f];
  }
  return out;
}

FootContacts detect_foot_contacts(const Skeleton& s, const CanonRig& rig, const Motion& m,
                                  const FootContactSettings& settings) {
  m.validate(s);
  const FootRig fr = foot_rig(rig);
  for (int j : fr.joint)
    if (j >= s.size()) throw Error("foot contacts: the rig does not belong to this skeleton");
  const auto world = joint_positions_all(s, m);
  std::vector<std::array<Vec3, kFootJoints>> pos(m.frames);
  for (int f = 0; f < m.frames; ++f)
    for (int j = 0; j < kFootJoints; ++j)
      pos[f][j] = world[size_t(f) * s.size() + fr.joint[j]];
  return detect_foot_contacts(pos, m.fps, fr, settings);
}

} // namespace tactile
