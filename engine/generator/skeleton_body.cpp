#include "engine/generator/skeleton_body.h"

#include "engine/core/error.h"
#include "engine/core/kinematics.h"
#include "engine/generator/body_plan.h"
#include "engine/generator/rig.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

namespace tactile::gen {

namespace {

// Canonical proportions of an average adult (raw units, see body_plan.cpp): ankle height as a
// fraction of the hip joint height, and the foot-to-toe direction of the T-pose.
constexpr float kAnkleOfLegs = 0.085f;
const Vec3 kFootToToe = Vec3(0.0f, -0.0545f, 0.135f).normalized();

class Poser {
public:
  Poser(const Skeleton& s, std::vector<Transform> local) : s_(s), local_(std::move(local)) { fk(); }
  Vec3 pos(int j) const { return world_[j].block<3, 1>(0, 3); }
  const std::vector<Transform>& local() const { return local_; }
  std::vector<Transform>& local() { return local_; }
  void fk() { forward_kinematics(s_, local_, world_); }
  // Rotates joint j (and its subtree) by the world rotation q about the joint's position.
  void rotate(int j, const Quat& q) {
    Mat4 nw = world_[j];
    nw.block<3, 3>(0, 0) = q.toRotationMatrix() * world_[j].block<3, 3>(0, 0);
    const int p = s_.parents[j];
    const Mat4 pw = p < 0 ? Mat4::Identity() : world_[p];
    local_[j].rotation = Transform::from_matrix(pw.inverse() * nw).rotation.normalized();
    fk();
  }
  // Turns joint j so that the direction to `point` becomes `dir`.
  void aim(int j, const Vec3& point, const Vec3& dir) {
    const Vec3 cur = point - pos(j);
    if (cur.norm() < 1e-6f) return;
    rotate(j, Quat::FromTwoVectors(cur.normalized(), dir.normalized()));
  }

private:
  const Skeleton& s_;
  std::vector<Transform> local_;
  std::vector<Mat4> world_;
};

// Mean position of the descendants of j at least `min_dist` away from it; false when none.
bool descendants_mean(const Skeleton& s, const Poser& P, int j, float min_dist, Vec3& out) {
  Vec3 sum = Vec3::Zero();
  int n = 0;
  for (int k = j + 1; k < s.size(); ++k) {
    int p = k;
    while (p > j)
      p = s.parents[p];
    if (p != j) continue;
    if ((P.pos(k) - P.pos(j)).norm() < min_dist) continue;
    sum += P.pos(k);
    ++n;
  }
  if (n == 0) return false;
  out = sum / float(n);
  return true;
}

int root_of(const Skeleton& s, int j) {
  while (s.parents[j] >= 0)
    j = s.parents[j];
  return j;
}

} // namespace

std::vector<Transform> reference_pose(const Asset& a) {
  const Skeleton& s = a.character.skeleton;
  if (a.character.has_mesh() || a.clips.empty() || a.clips[0].frames == 0) return s.rest;
  std::vector<Transform> t(s.size());
  for (int j = 0; j < s.size(); ++j)
    t[j] = a.clips[0].local(0, j);
  return t;
}

std::vector<Transform> straighten_to_t_pose(const Skeleton& s, const std::vector<Transform>& ref,
                                            const HumanoidMap& m) {
  Poser P(s, ref);
  auto J = [&](Canon c) { return m.joint[ci(c)]; };
  auto first_of = [&](std::initializer_list<Canon> cs) {
    for (Canon c : cs)
      if (J(c) >= 0) return J(c);
    return -1;
  };
  const int hips = J(Canon::Hips);
  const int lul = J(Canon::LeftUpLeg), rul = J(Canon::RightUpLeg);
  const int larm = J(Canon::LeftArm), rarm = J(Canon::RightArm);
  // Pelvis: up towards the chest, left hip on +X.
  {
    const int chest = first_of({Canon::Spine2, Canon::Neck, Canon::Head});
    P.rotate(hips, frame_rotation(P.pos(chest) - P.pos(hips), P.pos(lul) - P.pos(rul),
                                  Vec3::UnitY(), Vec3::UnitX()));
  }
  // Spine: each mapped joint points at the next one up, shoulders level.
  const Canon up_chain[] = {Canon::Spine, Canon::Spine1, Canon::Spine2, Canon::Neck, Canon::Head};
  for (int k = 0; k < 3; ++k) {
    const int j = J(up_chain[k]);
    if (j < 0) continue;
    int next = -1;
    for (int n = k + 1; n < 5 && next < 0; ++n)
      if (J(up_chain[n]) >= 0 && (P.pos(J(up_chain[n])) - P.pos(j)).norm() > 1e-4f)
        next = J(up_chain[n]);
    if (next < 0) continue;
    P.rotate(j, frame_rotation(P.pos(next) - P.pos(j), P.pos(larm) - P.pos(rarm), Vec3::UnitY(),
                               Vec3::UnitX()));
  }
  if (J(Canon::Neck) >= 0) P.aim(J(Canon::Neck), P.pos(J(Canon::Head)), Vec3::UnitY());
  for (int side = 0; side < 2; ++side) {
    const bool left = side == 0;
    const float sx = left ? 1.0f : -1.0f;
    const int up = J(left ? Canon::LeftUpLeg : Canon::RightUpLeg);
    const int knee = J(left ? Canon::LeftLeg : Canon::RightLeg);
    const int ankle = J(left ? Canon::LeftFoot : Canon::RightFoot);
    const int toe = J(left ? Canon::LeftToeBase : Canon::RightToeBase);
    P.aim(up, P.pos(knee), -Vec3::UnitY());
    P.aim(knee, P.pos(ankle), -Vec3::UnitY());
    if (toe >= 0) P.aim(ankle, P.pos(toe), kFootToToe);
    const int arm = J(left ? Canon::LeftArm : Canon::RightArm);
    const int fore = J(left ? Canon::LeftForeArm : Canon::RightForeArm);
    const int hand = J(left ? Canon::LeftHand : Canon::RightHand);
    P.aim(arm, P.pos(fore), Vec3(sx, 0, 0));
    P.aim(fore, P.pos(hand), Vec3(sx, 0, 0));
    Vec3 tip;
    if (descendants_mean(s, P, hand, 0.01f * (P.pos(hand) - P.pos(fore)).norm() / 0.25f, tip))
      P.aim(hand, tip, Vec3(sx, 0, 0));
  }
  // Hip joints centred over the origin.
  const Vec3 mid = 0.5f * (P.pos(lul) + P.pos(rul));
  P.local()[root_of(s, hips)].translation -= Vec3(mid.x(), 0.0f, mid.z());
  return P.local();
}

Character make_character_for_skeleton(const Asset& asset, const BodyParams& params_in,
                                      const CharacterOptions& options, const std::string& map_json,
                                      BuildReport* report, std::vector<std::string>* notes) {
  const std::string& file = asset.character.source_path;
  BodyParams P = params_in;
  P.validate();
  check_vertex_count(options.vertices);
  if (options.fingers)
    throw Error(file, "finger joints cannot be added to a given skeleton (mitten hands only)");
  const Skeleton& s = asset.character.skeleton;
  HumanoidMap m;
  try {
    m = map_humanoid(s, map_json);
  } catch (const Error& e) {
    throw Error(file, std::string("cannot build a body around this skeleton: ") + e.what());
  }
  auto J = [&](Canon c) { return m.joint[ci(c)]; };
  std::vector<Transform> tpose = straighten_to_t_pose(s, reference_pose(asset), m);

  // Floor and scale from the straightened legs and head: the ankle sits at the canonical
  // fraction of the hip joint height, the head joint at the parameters' canonical height.
  std::vector<Mat4> world;
  forward_kinematics(s, tpose, world);
  auto at = [&](int j) -> Vec3 { return world[j].block<3, 1>(0, 3); };
  const float ankle_y = std::min(at(J(Canon::LeftFoot)).y(), at(J(Canon::RightFoot)).y());
  const float hip_y = 0.5f * (at(J(Canon::LeftUpLeg)).y() + at(J(Canon::RightUpLeg)).y());
  const float floor = (ankle_y - kAnkleOfLegs * hip_y) / (1.0f - kAnkleOfLegs);
  const int root = root_of(s, J(Canon::Hips));
  tpose[root].translation.y() -= floor;
  forward_kinematics(s, tpose, world);

  const BodyLayout canon = canonical_layout(P);
  const float head_raw = canon.joints[ci(Canon::Head)].y();
  const float ankle_raw = canon.joints[ci(Canon::LeftFoot)].y();
  const float scale =
      (at(J(Canon::Head)).y() - at(J(Canon::LeftFoot)).y()) / (head_raw - ankle_raw);
  const float height = at(J(Canon::Head)).y() + 0.17f * P.head_size * scale;
  if (!std::isfinite(scale) || height < 0.3f || height > 3.0f)
    throw Error(file, "the skeleton's estimated height (" + std::to_string(height) +
                          " m, head joint over ankles) is implausible: wrong units? (BVH: "
                          "try --bvh-scale)");
  P.height = height;

  // The layout: limbs from the skeleton, torso, neck and head from the canonical proportions
  // between the skeleton's hip joints, neck base and head joint.
  BodyLayout L = canon;
  L.scale = scale;
  auto raw = [&](Canon c) -> Vec3 { return at(J(c)) / scale; };
  L.legs = 0.5f * (raw(Canon::LeftUpLeg).y() + raw(Canon::RightUpLeg).y());
  const float head_y = raw(Canon::Head).y();
  const float neck_y = J(Canon::Neck) >= 0 ? raw(Canon::Neck).y() : head_y - 0.15f * P.neck_ratio;
  L.torso = neck_y - L.legs;
  if (L.torso <= 0.1f)
    throw Error(file, "the skeleton's neck is not above its hips in the reference pose");
  L.torso_stretch = std::max(1.0f, L.torso / (0.53f * P.torso_ratio));
  auto& W = L.joints;
  W[ci(Canon::Hips)] = Vec3(0, L.legs + 0.08f * L.torso, -0.005f);
  W[ci(Canon::Spine)] = Vec3(0, L.legs + 0.25f * L.torso, -0.01f);
  W[ci(Canon::Spine1)] = Vec3(0, L.legs + 0.45f * L.torso, -0.01f);
  W[ci(Canon::Spine2)] = Vec3(0, L.legs + 0.65f * L.torso, -0.005f);
  W[ci(Canon::Neck)] = Vec3(0, neck_y, -0.015f);
  W[ci(Canon::Head)] = Vec3(0, head_y, 0.0f);
  L.shoulder_y = 0.5f * (raw(Canon::LeftArm).y() + raw(Canon::RightArm).y());
  L.shoulder_x = 0.5f * (raw(Canon::LeftArm).x() - raw(Canon::RightArm).x());
  L.hip_x = 0.5f * (raw(Canon::LeftUpLeg).x() - raw(Canon::RightUpLeg).x());
  float fa = 0;
  for (int side = 0; side < 2; ++side) {
    const bool left = side == 0;
    const float sx = left ? 1.0f : -1.0f;
    for (Canon c : {Canon::LeftUpLeg, Canon::LeftLeg, Canon::LeftFoot, Canon::LeftArm,
                    Canon::LeftForeArm, Canon::LeftHand}) {
      // Right-side canonical joints follow the left ones 4 places later (legs and arms).
      const Canon cs = left ? c : Canon(ci(c) + 4);
      W[ci(cs)] = raw(cs);
    }
    const Canon toe = left ? Canon::LeftToeBase : Canon::RightToeBase;
    const Vec3 foot = W[ci(left ? Canon::LeftFoot : Canon::RightFoot)];
    W[ci(toe)] = J(toe) >= 0 ? raw(toe) : Vec3(foot.x() + sx * 0.004f, 0.022f, foot.z() + 0.135f);
    const Vec3 arm = W[ci(left ? Canon::LeftArm : Canon::RightArm)];
    W[ci(left ? Canon::LeftShoulder : Canon::RightShoulder)] =
        Vec3(sx * 0.025f, L.shoulder_y - 0.01f, -0.015f);
    L.clavicle_end[side] = arm + Vec3(-sx * 0.01f, 0.0f, -0.005f);
    fa += 0.5f * (W[ci(left ? Canon::LeftHand : Canon::RightHand)] -
                  W[ci(left ? Canon::LeftForeArm : Canon::RightForeArm)])
                     .norm();
  }
  L.forearm_length = fa;
  L.forearm_bulge = 0.36f * fa;

  // Primitives of a canonical joint the skeleton lacks go to its nearest mapped ancestor.
  std::array<int, kCanonCount> owner;
  for (int c = 0; c < kCanonCount; ++c) {
    int o = m.joint[c];
    if (o < 0) {
      const int a = nearest_mapped_ancestor(m, Canon(c));
      o = a >= 0 ? m.joint[a] : J(Canon::Hips);
    }
    owner[c] = o;
  }
  BodyPlan plan;
  plan.name = std::filesystem::path(file).stem().string();
  if (plan.name.empty()) plan.name = "skeleton";
  plan.skeleton = s;
  plan.skeleton.rest = tpose;
  add_body_field(P, L, owner, plan.field);
  scale_body_field(plan.field, scale);
  plan.field.floor_y = 0.0f;
  plan.field.finalize();
  plan.feature_size = 0.0085f * scale * P.hand_size;
  Character c;
  try {
    c = build_character(plan, options, true, report);
  } catch (const Cancelled&) {
    throw;
  } catch (const Error& e) {
    throw Error(file, e.what());
  }
  c.name = plan.name;
  c.source_path = file;
  if (notes) {
    char line[200];
    std::snprintf(line, sizeof line,
                  "reference pose: %s; estimated height %.3f m; %d of 22 canonical joints mapped",
                  asset.character.has_mesh() || asset.clips.empty()
                      ? "the bind pose"
                      : ("frame 0 of clip '" + asset.clips[0].name + "'").c_str(),
                  double(height),
                  int(std::count_if(m.joint.begin(), m.joint.end(), [](int j) { return j >= 0; })));
    notes->push_back(line);
  }
  return c;
}

} // namespace tactile::gen
