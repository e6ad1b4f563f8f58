#include "engine/generator/motions.h"

#include "engine/core/error.h"
#include "engine/core/kinematics.h"
#include "engine/generator/author.h"
#include "engine/generator/locomotion.h"
#include "engine/generator/rig.h"

#include <algorithm>
#include <cmath>
#include <functional>

namespace tactile::gen {

namespace {

constexpr float kFps = 30.0f;

Vec3 joint_pos(const Author& a, const Pose& p, Canon c) {
  return a.world(p)[a.rig().need(c)].block<3, 1>(0, 3);
}

// The x of the character's own origin in pose p: its skeleton root above the hips (where a
// file puts the figure: the plane the body is built around, whatever a joint's small offset
// off it; the Monk's chest sits off it).
float midline_x(const Author& a, const Pose& p) {
  const auto& parents = a.character().skeleton.parents;
  int root = a.rig().need(Canon::Hips);
  while (parents[root] >= 0)
    root = parents[root];
  return a.world(p)[root](0, 3);
}

float lift_hand(const Author& a, Pose& p, Side s, float start_above = 0);

// The same pose with side s's palm moved `away` along the surface normal of its target, and
// the hand lifted out of the body where it would sink in deeper than the contact tolerance (4
// mm, scaled; on a bulky body the palm's stand-off alone can leave the rest of the hand inside).
Pose approach_pose(const Author& a, const Pose& contact_pose, Side s, int target_vertex,
                   const Vec3& finger_hint, const Vec3& pole, float away) {
  Pose p = contact_pose;
  Vec3 point = a.vertex(contact_pose, target_vertex);
  Vec3 n = a.normal(contact_pose, target_vertex);
  a.place_palm_at(p, s, point + n * away, n, finger_hint, pole);
  lift_hand(a, p, s, 0.004f * a.scale()); // past the contact tolerance only
  return p;
}

// A palm goal for path keys: the target vertex, how the palm is held, and the offset from the
// target (along the target's normal `normal_offset`, plus `extra` in world space) at key u.
struct PalmGoal {
  Side side;
  int target;      ///< the vertex the hand vertex goes to
  int orient;      ///< the vertex whose normal orients the palm
  int hand_vertex; ///< -1: the palm vertex
  Vec3 fingers, pole;
  float standoff;
  std::function<Vec3(const Vec3& normal, float u)> offset;
};

// Keys u = 1/n .. 1 of a Cartesian palm path starting from `start` (targets re-skinned at every
// key, both hands placed twice per key because a target may sit on the other arm).
std::vector<Pose> palm_path(const Author& a, const Pose& start, const std::vector<PalmGoal>& goals,
                            int n) {
  std::vector<Pose> keys;
  Pose p = start;
  for (int k = 1; k <= n; ++k) {
    const float u = float(k) / float(n);
    for (int it = 0; it < 2; ++it)
      for (const auto& g : goals) {
        Vec3 point = a.vertex(p, g.target), nrm = a.normal(p, g.orient);
        a.place_palm_at(p, g.side, point + g.offset(nrm, u), nrm, g.fingers, g.pole,
                        u >= 1.0f ? g.standoff : 0.0f, g.hand_vertex);
      }
    keys.push_back(p);
  }
  return keys;
}

// Copies side s's arm (upper arm, forearm, hand and fingers) local rotations from `src`.
void copy_arm(const Author& a, Pose& dst, const Pose& src, Side s) {
  const Rig& rig = a.rig();
  const Skeleton& sk = rig.skeleton();
  const int arm = rig.need(s == Side::Left ? Canon::LeftArm : Canon::RightArm);
  for (int j = 0; j < sk.size(); ++j) {
    int p = j;
    while (p >= 0 && p != arm)
      p = sk.parents[p];
    if (p == arm) dst.local[j] = src.local[j];
  }
}

std::vector<ContactEntry> join(std::vector<ContactEntry> x, const std::vector<ContactEntry>& y) {
  x.insert(x.end(), y.begin(), y.end());
  return x;
}

void check_depth(const Author& a, const Pose& p, const char* what) {
  for (Side s : {Side::Left, Side::Right}) {
    float d = a.hand_depth(p, s);
    if (d > 0.004f * a.scale())
      throw Error(a.character().source_path, std::string("could not place the ") + what +
                                                 " contact: a hand sinks " + millimetres(d) +
                                                 " into the body");
  }
}

// Lifts side s's hand out of the body in pose p, along the body's normal where it sinks
// deepest, by turning the upper arm about the shoulder (the rest of the arm follows rigidly, so
// a key that needs no lift is unchanged and a small lift is a small turn). Nothing is lifted
// unless the hand sinks deeper than `start_above`. Returns the depth before the lift.
float lift_hand(const Author& a, Pose& p, Side s, float start_above) {
  const float s_ = a.scale();
  const Canon arm_c = s == Side::Left ? Canon::LeftArm : Canon::RightArm;
  const int arm = a.rig().need(arm_c);
  float before = 0;
  for (int it = 0; it < 8; ++it) {
    // The deepest hand vertex's signed distance is Author::hand_depth's depth (same query).
    Author::Deepest d;
    const float depth = a.deepest(p, s, a.hand(s).others, d) ? std::max(0.0f, -d.distance) : 0;
    if (it == 0) before = depth;
    if (depth <= std::max(0.0002f * s_, it == 0 ? start_above : 0.0f)) break;
    const Vec3 n = a.normal(p, d.other_vertex);
    const Vec3 hv = a.vertex(p, d.hand_vertex);
    const std::vector<Mat4> w = a.world(p);
    const Vec3 shoulder = w[arm].block<3, 1>(0, 3);
    const Vec3 from = hv - shoulder, to = hv + n * (depth + 0.0005f * s_) - shoulder;
    if (from.norm() < 1e-6f || to.norm() < 1e-6f) break;
    const Quat turn = Quat::FromTwoVectors(from, to);
    a.rig().set_deltas(p, {{arm_c, (turn * a.rig().delta(p, arm, w)).normalized()}});
  }
  return before;
}

// Timeline::move, unless a hand would sink more than the contact tolerance (4 mm, scaled) into
// the body on the way: joint-space interpolation can sweep a hand through a bulky belly or a
// beard between two clear poses. The move is then a path of three keys per frame on the same
// interpolation, each key's sunk hand lifted out (lift_hand) so that it glides over the surface;
// the ends stay. The lifted path is kept when it is within the tolerance or at most half as deep
// as the plain move (checked at its keys and halfway between them); otherwise, and for moves
// within the tolerance, the plain move.
void move_clear(const Author& a, Timeline& tl, const Pose& to, float seconds) {
  const Pose from = tl.current();
  const int frames = std::max(2, int(std::lround(seconds * kFps)));
  const float tolerance = 0.004f * a.scale();
  auto keys_of = [&](int n) {
    std::vector<Pose> keys(n);
    for (int k = 1; k < n; ++k)
      keys[k - 1] = interpolate(from, to, float(k) / float(n));
    keys[n - 1] = to;
    return keys;
  };
  std::vector<Pose> keys = keys_of(frames);
  bool deep = false; // a key deeper than the tolerance (the first one found is enough)
  for (int k = 0; k + 1 < frames && !deep; ++k)
    for (Side s : {Side::Left, Side::Right})
      if (!deep) deep = a.hand_depth(keys[k], s) > tolerance;
  if (!deep) {
    tl.move(to, seconds);
    return;
  }
  // Three keys per frame: a hand can go from touching to deep within a frame's step.
  keys = keys_of(3 * frames);
  float plain = 0; // the plain move's depth at those keys
  for (size_t k = 0; k + 1 < keys.size(); ++k)
    for (Side s : {Side::Left, Side::Right})
      plain = std::max(plain, lift_hand(a, keys[k], s));
  // Kept only when the lifted path (its keys and the poses halfway between them) is at most half
  // as deep: a hand vertex that passes through a thin part (a fist's fingers, a beard) reads as
  // deep on the part's far side for one key, and lifting it there would only jerk the hand.
  const float limit = std::max(tolerance, 0.5f * plain); // kept when within either
  float lifted = 0;
  Pose previous = from;
  for (size_t k = 0; k < keys.size() && lifted <= limit; ++k) { // stops once past the limit
    const Pose half = interpolate(previous, keys[k], 0.5f);
    for (Side s : {Side::Left, Side::Right})
      lifted = std::max({lifted, a.hand_depth(half, s), a.hand_depth(keys[k], s)});
    previous = keys[k];
  }
  if (lifted > limit) {
    tl.move(to, seconds);
    return;
  }
  tl.path(keys, seconds);
}

// ---------------------------------------------------------------- clap

void clap(const Author& a, Timeline& tl, int claps) {
  const float s = a.scale();
  const Pose& idle = a.idle();
  // Meeting point in front of the chest.
  const Vec3 chest = joint_pos(a, idle, Canon::Spine2) + Vec3(0, 0.08f * s, 0);
  int front = a.surface_vertex(idle, chest, Vec3::UnitZ(), {Canon::Spine2, Canon::Spine1});
  Vec3 meet(midline_x(a, idle), chest.y(), a.vertex(idle, front).z() + 0.27f * s);
  const Vec3 fingers(0, 0.45f, 1.0f);
  const Vec3 pole_l(1, -1, -0.3f), pole_r(-1, -1, -0.3f);
  // Arms too short for that (a broad chest, a chibi): the hands meet nearer the chest, down
  // to 11 cm (scaled) in front of it.
  for (int k = 0; k <= 8; ++k) { // 27 cm down to 11 cm in 2 cm steps
    const float z = (0.27f - 0.02f * float(k)) * s;
    meet.z() = a.vertex(idle, front).z() + z;
    Pose p = idle;
    const float d =
        std::max(a.place_palm_at(p, Side::Left, meet, Vec3::UnitX(), fingers, pole_l),
                 a.place_palm_at(p, Side::Right, meet, -Vec3::UnitX(), fingers, pole_r));
    if (d < 0.002f * s) break;
  }
  auto both = [&](float gap, float standoff, int hv_l, int hv_r) {
    Pose p = idle;
    a.place_palm_at(p, Side::Left, meet + Vec3(gap, 0, 0), Vec3::UnitX(), fingers, pole_l, standoff,
                    hv_l);
    a.place_palm_at(p, Side::Right, meet - Vec3(gap, 0, 0), -Vec3::UnitX(), fingers, pole_r,
                    standoff, hv_r);
    return p;
  };
  // The touching vertices: start with the palm vertices; while a hand sinks into the other,
  // make the deepest vertex pair the touching pair (both meet at the meeting point).
  const float standoff = 0.0004f * s;
  int hv_l = -1, hv_r = -1;
  Pose closed = both(0, standoff, hv_l, hv_r);
  const auto& right_probe = a.hand(Side::Right).probe;
  for (int k = 0; k < 6; ++k) {
    Author::Deepest d;
    if (!a.deepest(closed, Side::Left, right_probe, d) || d.distance >= -0.0015f * s) break;
    hv_l = d.hand_vertex;
    hv_r = d.other_vertex;
    closed = both(0, standoff, hv_l, hv_r);
  }
  const Pose open = both(0.09f * s, 0, hv_l, hv_r);
  const Pose raised = both(0.16f * s, 0, hv_l, hv_r);
  // The right hand and its fingers.
  std::vector<int> right_hand;
  for (int j = 0; j < int(right_probe.size()); ++j)
    if (right_probe[j]) right_hand.push_back(j);
  auto contacts = a.contact(closed, Side::Left, right_hand);
  check_depth(a, closed, "clap");
  move_clear(a, tl, raised, 0.75f);
  for (int k = 0; k < claps; ++k) {
    move_clear(a, tl, closed, k == 0 ? 0.22f : 0.16f);
    tl.hold(2.0f / kFps, contacts);
    move_clear(a, tl, open, 0.2f);
  }
  tl.hold(0.1f);
  move_clear(a, tl, idle, 0.8f);
}

// ---------------------------------------------------------------- hands on hips

void hands_on_hips(const Author& a, Timeline& tl) {
  const float s = a.scale();
  const Pose& idle = a.idle();
  const Vec3 hips = joint_pos(a, idle, Canon::Hips), spine = joint_pos(a, idle, Canon::Spine);
  // Between the hips and spine joints, but at least 8.5 cm (scaled) above the hip joints:
  // skeletons whose pelvis joint sits low (CC_Base) would otherwise aim at the thighs.
  const float legs_y =
      std::max(joint_pos(a, idle, Canon::LeftUpLeg).y(), joint_pos(a, idle, Canon::RightUpLeg).y());
  const float y0 = std::max(hips.y() + 0.55f * (spine.y() - hips.y()), legs_y + 0.085f * s);
  const Vec3 fingers(0, -0.7f, 0.7f);
  const auto others = joints_of(
      a.rig(), {Canon::Hips, Canon::Spine, Canon::Spine1, Canon::LeftUpLeg, Canon::RightUpLeg});
  Pose contact;
  std::vector<ContactEntry> all;
  int tv[2];
  auto place = [&](float y) {
    contact = idle;
    all.clear();
    for (int k = 0; k < 2; ++k) {
      const Side side = k == 0 ? Side::Left : Side::Right;
      const float sx = k == 0 ? 1.0f : -1.0f;
      tv[k] = a.surface_vertex(idle, Vec3(midline_x(a, idle), y, hips.z()), Vec3(sx, 0, 0.15f),
                               {Canon::Hips, Canon::Spine});
      all = join(all, a.touch(contact, side, tv[k], fingers, Vec3(sx, 0, -0.5f), others));
    }
    check_depth(a, contact, "hands-on-hips");
  };
  // Arms too short for the hips at that height (or a waist too coarse there): the hands go
  // higher, up to the spine joint's height.
  const float y1 = std::max(y0, spine.y());
  for (int k = 0;; ++k) {
    const float y = y0 + float(k) * 0.02f * s;
    if (k > 200)
      throw Error(a.character().source_path, "could not place the hands-on-hips contact");
    try {
      place(std::min(y, y1));
      break;
    } catch (const Cancelled&) {
      throw;
    } catch (const Error&) {
      if (y >= y1) throw;
    }
  }
  Pose approach = contact;
  for (int k = 0; k < 2; ++k) {
    const float sx = k == 0 ? 1.0f : -1.0f;
    approach = approach_pose(a, approach, k == 0 ? Side::Left : Side::Right, tv[k], fingers,
                             Vec3(sx, 0, -0.5f), 0.07f * s);
  }
  move_clear(a, tl, approach, 0.9f);
  move_clear(a, tl, contact, 0.45f);
  tl.hold(1.3f, all);
  move_clear(a, tl, approach, 0.35f);
  move_clear(a, tl, idle, 0.8f);
}

// ---------------------------------------------------------------- one hand on a body part

struct OneHand {
  Side side;
  std::vector<Canon> parts; ///< the ray's target parts
  Vec3 origin, dir;         ///< the ray
  Vec3 fingers, pole;
  std::vector<Canon> others; ///< groups the pairs may use
};

void one_hand(const Author& a, Timeline& tl, const OneHand& h, const char* what, const Pose& body) {
  const float s = a.scale();
  int tv = a.surface_vertex(body, h.origin, h.dir, h.parts);
  Pose contact = body;
  auto entries = a.touch(contact, h.side, tv, h.fingers, h.pole, joints_of(a.rig(), h.others));
  check_depth(a, contact, what);
  Pose approach = approach_pose(a, contact, h.side, tv, h.fingers, h.pole, 0.07f * s);
  move_clear(a, tl, approach, 0.9f);
  move_clear(a, tl, contact, 0.45f);
  tl.hold(1.2f, entries);
  move_clear(a, tl, approach, 0.35f);
  move_clear(a, tl, a.idle(), 0.8f);
}

OneHand head_spec(const Author& a) {
  const Pose& idle = a.idle();
  const Vec3 head = joint_pos(a, idle, Canon::Head) + Vec3(0, 0.08f * a.scale(), 0);
  return {Side::Right,
          {Canon::Head},
          head,
          Vec3(-0.15f, 1, 0.12f),
          Vec3(1, 0, 0.6f),
          Vec3(-1, 0.3f, -0.2f),
          {Canon::Head, Canon::Neck}};
}

OneHand chest_spec(const Author& a) {
  const Pose& idle = a.idle();
  const Vec3 chest = joint_pos(a, idle, Canon::Spine2) + Vec3(0, 0.07f * a.scale(), 0);
  return {Side::Right,
          {Canon::Spine2, Canon::Spine1},
          chest,
          Vec3(0.35f, 0.05f, 1),
          Vec3(1, 0.5f, 0),
          Vec3(-0.6f, -1, 0.1f),
          {Canon::Spine, Canon::Spine1, Canon::Spine2, Canon::Neck, Canon::LeftShoulder,
           Canon::LeftArm}};
}

// ---------------------------------------------------------------- hands on knees

void hands_on_knees(const Author& a, Timeline& tl) {
  const Rig& rig = a.rig();
  const float s = a.scale();
  const Pose& idle = a.idle();
  const float leg = rig.rest_position(Canon::Hips).y();
  // The body bent forward by `bend` degrees, knees bent to keep the feet planted.
  auto bent = [&](float bend) {
    Pose body = idle;
    body.hips_offset = Vec3(0, -0.14f * leg, -0.07f * leg);
    rig.set_deltas(body, {{Canon::Hips, axis_angle(Vec3::UnitX(), 0.45f * bend)},
                          {Canon::Spine, axis_angle(Vec3::UnitX(), 0.7f * bend)},
                          {Canon::Spine1, axis_angle(Vec3::UnitX(), 0.85f * bend)},
                          {Canon::Spine2, axis_angle(Vec3::UnitX(), bend)},
                          {Canon::Neck, axis_angle(Vec3::UnitX(), 0.55f * bend)},
                          {Canon::Head, axis_angle(Vec3::UnitX(), 0.2f * bend)}});
    for (Side side : {Side::Left, Side::Right}) {
      const bool L = side == Side::Left;
      Vec3 ankle = rig.rest_position(L ? Canon::LeftFoot : Canon::RightFoot);
      rig.solve_leg(body, side, ankle, Vec3(L ? 0.15f : -0.15f, 0, 1), Quat::Identity());
    }
    return body;
  };
  // Bend more until both hands can reach the knees.
  Pose body;
  float bend = 40.0f;
  for (; bend <= 75.0f; bend += 5.0f) {
    body = bent(bend);
    // Reach: shoulder to knee against the arm length.
    const Vec3 sh = joint_pos(a, body, Canon::LeftArm), kn = joint_pos(a, body, Canon::LeftLeg);
    const float arm = rig.bone_length(Canon::LeftArm, Canon::LeftForeArm) +
                      rig.bone_length(Canon::LeftForeArm, Canon::LeftHand);
    if ((kn - sh).norm() < 0.92f * arm) break;
  }
  bend = std::min(bend, 75.0f);
  Pose contact;
  std::vector<ContactEntry> all;
  std::vector<int> tvs;
  const Vec3 fingers_down(0, -1, 0.35f);
  auto place = [&] {
    contact = body;
    all.clear();
    tvs.clear();
    for (Side side : {Side::Left, Side::Right}) {
      const bool L = side == Side::Left;
      const Vec3 hip = joint_pos(a, body, L ? Canon::LeftUpLeg : Canon::RightUpLeg);
      const Vec3 knee = joint_pos(a, body, L ? Canon::LeftLeg : Canon::RightLeg);
      const Vec3 axis = (knee - hip).normalized();
      const Vec3 origin = knee - axis * (0.07f * leg);
      Vec3 up_front = Vec3(0, 0.5f, 1) - axis * axis.dot(Vec3(0, 0.5f, 1));
      int tv = a.surface_vertex(
          body, origin, up_front,
          {L ? Canon::LeftUpLeg : Canon::RightUpLeg, L ? Canon::LeftLeg : Canon::RightLeg});
      tvs.push_back(tv);
      const Vec3 pole(L ? 1.0f : -1.0f, 0.3f, -0.4f);
      auto others = joints_of(
          rig, {L ? Canon::LeftUpLeg : Canon::RightUpLeg, L ? Canon::LeftLeg : Canon::RightLeg});
      all = join(all, a.touch(contact, side, tv, fingers_down, pole, others));
    }
    check_depth(a, contact, "hands-on-knees");
  };
  // Short arms for their legs (the reach test above is a guess): bend further, up to 90 degrees.
  for (;;) {
    try {
      place();
      break;
    } catch (const Cancelled&) {
      throw;
    } catch (const Error&) {
      if (bend >= 90.0f) throw;
      bend += 5.0f;
      body = bent(bend);
    }
  }
  Pose approach = contact;
  for (int k = 0; k < 2; ++k) {
    const bool L = k == 0;
    approach = approach_pose(a, approach, L ? Side::Left : Side::Right, tvs[k], fingers_down,
                             Vec3(L ? 1.0f : -1.0f, 0.3f, -0.4f), 0.06f * s);
  }
  move_clear(a, tl, approach, 1.1f);
  move_clear(a, tl, contact, 0.4f);
  tl.hold(1.3f, all);
  move_clear(a, tl, approach, 0.35f);
  move_clear(a, tl, idle, 1.0f);
}

// ---------------------------------------------------------------- arms crossed

void arms_crossed(const Author& a, Timeline& tl) {
  const Rig& rig = a.rig();
  const float s = a.scale();
  const Pose& idle = a.idle();
  // A first guess: upper arms down and forward, forearms folded across the chest.
  Pose p = idle;
  {
    std::vector<std::pair<Canon, Quat>> d;
    for (int k = 0; k < 2; ++k) {
      const bool L = k == 0;
      Quat arm = axis_angle(Vec3::UnitX(), -35.0f) * axis_angle(Vec3::UnitZ(), L ? -62.0f : 62.0f);
      Vec3 hinge = arm * Vec3(0, L ? -1.0f : 1.0f, 0);
      Quat fore = axis_angle(hinge, 115.0f) * arm;
      d.push_back({L ? Canon::LeftArm : Canon::RightArm, arm});
      d.push_back({L ? Canon::LeftForeArm : Canon::RightForeArm, fore});
      d.push_back({L ? Canon::LeftHand : Canon::RightHand, fore});
    }
    rig.set_deltas(p, d);
  }
  // Targets: the outer side of the other upper arm, fingers wrapping backwards, elbows
  // forward; the left hand grips higher (45 % down the arm) than the right (60 %), so the
  // forearms stack instead of colliding.
  auto target_on = [&](const Pose& pose, Side arm_side, float along, const Vec3& dir) {
    const bool L = arm_side == Side::Left;
    Vec3 sh = joint_pos(a, pose, L ? Canon::LeftArm : Canon::RightArm);
    Vec3 el = joint_pos(a, pose, L ? Canon::LeftForeArm : Canon::RightForeArm);
    Vec3 mid = sh + along * (el - sh);
    return a.surface_vertex(pose, mid, dir, {L ? Canon::LeftArm : Canon::RightArm});
  };
  const int tv_l = target_on(p, Side::Right, 0.45f, Vec3(-1, 0, 0.25f)); // left hand, right arm
  const int tv_r = target_on(p, Side::Left, 0.6f, Vec3(1, 0, 0.25f));    // right hand, left arm
  const Vec3 fingers_l(0, -0.2f, -1), fingers_r(0, -0.2f, -1);
  const Vec3 pole_l(0.3f, -0.6f, 1), pole_r(-0.3f, -0.6f, 1);
  const auto others_l = joints_of(rig, {Canon::RightArm, Canon::RightShoulder, Canon::RightForeArm,
                                        Canon::Spine1, Canon::Spine2});
  const auto others_r = joints_of(
      rig, {Canon::LeftArm, Canon::LeftShoulder, Canon::LeftForeArm, Canon::Spine1, Canon::Spine2});
  // Each hand's target moves with the other arm: alternate until both settle. While a hand
  // sinks into the body, its deepest vertex becomes its touching vertex (see Author::touch).
  const int orient[2] = {tv_l, tv_r};
  int target[2] = {tv_l, tv_r}, hv[2] = {-1, -1};
  const Vec3 fingers[2] = {fingers_l, fingers_r}, poles[2] = {pole_l, pole_r};
  const float standoff = 0.0006f * s;
  for (int round = 0; round < 6; ++round) {
    for (int it = 0; it < 8; ++it)
      for (int k = 0; k < 2; ++k) {
        const Side side = k == 0 ? Side::Left : Side::Right;
        a.place_palm_at(p, side, a.vertex(p, target[k]), a.normal(p, orient[k]), fingers[k],
                        poles[k], standoff, hv[k]);
      }
    bool settled = true;
    for (int k = 0; k < 2; ++k) {
      const Side side = k == 0 ? Side::Left : Side::Right;
      Author::Deepest d;
      if (a.deepest(p, side, a.hand(side).others, d) && d.distance < -0.0015f * s) {
        hv[k] = d.hand_vertex;
        target[k] = d.other_vertex;
        settled = false;
      }
    }
    if (settled) break;
  }
  const auto cl = a.contact(p, Side::Left, others_l);
  const auto cr = a.contact(p, Side::Right, others_r);
  check_depth(a, p, "arms-crossed");
  // Approach on straight palm paths: the upper (left) hand from the front, the lower (right)
  // hand from below and well out along its target's normal (12 cm: it waits there while the
  // left forearm folds in front of it), each ending along its target's normal, so neither
  // passes through the other forearm.
  std::vector<PalmGoal> goals = {{Side::Left, target[0], orient[0], hv[0], fingers_l, pole_l,
                                  standoff,
                                  [s](const Vec3& n, float u) -> Vec3 {
                                    return (1 - u) * (0.06f * s * n + Vec3(0, 0, 0.05f) * s);
                                  }},
                                 {Side::Right, target[1], orient[1], hv[1], fingers_r, pole_r,
                                  standoff, [s](const Vec3& n, float u) -> Vec3 {
                                    return (1 - u) * (0.12f * s * n + Vec3(0, -0.05f, 0) * s);
                                  }}};
  Pose approach = palm_path(a, p, goals, 1).back(); // offsets at u = 1 are zero: re-place
  {
    // The pose at u = 0, solved from the contact pose.
    Pose q = p;
    for (int it = 0; it < 2; ++it)
      for (const auto& g : goals) {
        Vec3 point = a.vertex(q, g.target), nrm = a.normal(q, g.orient);
        a.place_palm_at(q, g.side, point + g.offset(nrm, 0.0f), nrm, g.fingers, g.pole, 0.0f,
                        g.hand_vertex);
      }
    approach = q;
  }
  std::vector<Pose> in = palm_path(a, approach, goals, 6);
  in.back() = p;
  std::vector<Pose> out(in.rbegin() + 1, in.rend());
  out.push_back(approach);
  // Via pose: forearms forward and apart, the left hand higher (the folding and unfolding
  // pass through it, so the forearms never sweep through each other or the chest).
  Pose via = idle;
  {
    std::vector<std::pair<Canon, Quat>> d;
    for (int k = 0; k < 2; ++k) {
      const bool L = k == 0;
      Quat arm = axis_angle(Vec3::UnitX(), L ? -25.0f : -15.0f) *
                 axis_angle(Vec3::UnitZ(), L ? -70.0f : 70.0f);
      Vec3 hinge = arm * Vec3(0, L ? -1.0f : 1.0f, 0);
      Quat fore = axis_angle(hinge, L ? 80.0f : 68.0f) * arm;
      d.push_back({L ? Canon::LeftArm : Canon::RightArm, arm});
      d.push_back({L ? Canon::LeftForeArm : Canon::RightForeArm, fore});
      d.push_back({L ? Canon::LeftHand : Canon::RightHand, fore});
    }
    rig.set_deltas(via, d);
  }
  // The lower (right) arm folds first, then the upper (left) arm folds over it; unfolding
  // goes the other way round.
  Pose right_first = approach;
  copy_arm(a, right_first, via, Side::Left);
  move_clear(a, tl, via, 0.55f);
  move_clear(a, tl, right_first, 0.4f);
  move_clear(a, tl, approach, 0.4f);
  tl.path(in, 0.45f);
  tl.hold(1.4f, join(cl, cr));
  tl.path(out, 0.4f);
  move_clear(a, tl, right_first, 0.35f);
  move_clear(a, tl, via, 0.35f);
  move_clear(a, tl, idle, 0.7f);
}

// The frames next to an annotated contact run where the same pairs already touch (the last
// frame of an ease-in, the first of an ease-out: surfaces a millimetre or two apart) are
// contact frames too: a run grows frame by frame while every pair of its boundary frame is
// within the touch distance on the posed character (distances re-measured there).
void extend_touching_runs(const Character& c, const Motion& m, MotionAnnotation& a) {
  std::vector<Mat4> world;
  auto touching_copy = [&](int from, int at, std::vector<ContactEntry>& out) {
    forward_kinematics(c.skeleton, m, at, world);
    out = a.frames[size_t(from)].contacts;
    for (ContactEntry& e : out)
      for (ContactPair& p : e.pairs) {
        p.distance =
            (skin_vertex(c, p.hand_vertex, world) - skin_vertex(c, p.other_vertex, world)).norm();
        if (p.distance > a.touch_distance) return false;
      }
    return true;
  };
  const int n = int(a.frames.size());
  std::vector<ContactEntry> grown;
  for (int dir : {+1, -1})
    for (int f = dir > 0 ? 0 : n - 1; f >= 0 && f < n; f += dir) {
      const int g = f + dir;
      if (g < 0 || g >= n || a.frames[size_t(f)].contacts.empty() ||
          !a.frames[size_t(g)].contacts.empty())
        continue;
      if (touching_copy(f, g, grown)) a.frames[size_t(g)].contacts = grown;
    }
}

// The Timeline interpolates joint rotations and the hips offset between keys whose ankles are
// planted (solve_leg at the idle ankle), which does not keep the ankles planted in between: the
// forward bend of hands-on-knees sank the feet 3 cm into the floor mid-way. Every frame whose
// ankle left the idle pose's is re-solved onto it (knee forward, foot as in the idle pose).
void keep_feet_planted(const Author& a, std::vector<Pose>& poses) {
  const Rig& rig = a.rig();
  for (Side side : {Side::Left, Side::Right}) {
    const bool L = side == Side::Left;
    const Canon foot = L ? Canon::LeftFoot : Canon::RightFoot;
    if (rig.joint(foot) < 0) continue;
    const Vec3 ankle = joint_pos(a, a.idle(), foot);
    for (Pose& p : poses)
      if ((joint_pos(a, p, foot) - ankle).norm() > 1e-4f)
        rig.solve_leg(p, side, ankle, Vec3(L ? 0.15f : -0.15f, 0, 1), Quat::Identity());
  }
}

} // namespace

const std::vector<std::string>& motion_names() {
  static const std::vector<std::string> names = {"clap",           "hands-on-hips", "hand-on-head",
                                                 "hands-on-knees", "arms-crossed",  "hand-on-chest",
                                                 "walk",           "jump",          "long"};
  return names;
}

AuthoredMotion make_motion(const Character& c, const std::string& name, const ProgressFn& progress,
                           Facing facing) {
  if (std::find(motion_names().begin(), motion_names().end(), name) == motion_names().end()) {
    std::string list;
    for (const auto& n : motion_names())
      list += (list.empty() ? "" : ", ") + n;
    throw Error("unknown motion '" + name + "' (motions: " + list + ")");
  }
  report_progress(progress, 0.0, "preparing " + name);
  Author a(c);
  std::vector<Pose> poses;
  std::vector<FrameAnnotation> frames;
  if (name == "walk") {
    author_walk(a, kFps, poses, frames);
  } else if (name == "jump") {
    author_jump(a, kFps, poses, frames);
  } else {
    Timeline tl(a.idle(), kFps);
    tl.hold(0.4f);
    if (name == "clap") clap(a, tl, 3);
    if (name == "hands-on-hips") hands_on_hips(a, tl);
    if (name == "hand-on-head") one_hand(a, tl, head_spec(a), "hand-on-head", a.idle());
    if (name == "hand-on-chest") one_hand(a, tl, chest_spec(a), "hand-on-chest", a.idle());
    if (name == "hands-on-knees") hands_on_knees(a, tl);
    if (name == "arms-crossed") arms_crossed(a, tl);
    if (name == "long") {
      clap(a, tl, 2);
      tl.hold(0.3f);
      one_hand(a, tl, head_spec(a), "hand-on-head", a.idle());
      tl.hold(0.3f);
      one_hand(a, tl, chest_spec(a), "hand-on-chest", a.idle());
      tl.hold(0.3f);
      hands_on_hips(a, tl);
    }
    tl.hold(0.4f);
    tl.sample(poses, frames);
    keep_feet_planted(a, poses);
  }
  report_progress(progress, 0.9, "sampling " + name);
  AuthoredMotion out;
  out.motion = a.rig().to_motion(poses, kFps, name, facing == Facing::Own);
  out.annotation.character = c.name;
  out.annotation.vertices = c.mesh.vertex_count();
  out.annotation.motion = name;
  out.annotation.fps = kFps;
  out.annotation.frames = std::move(frames);
  extend_touching_runs(c, out.motion, out.annotation);
  report_progress(progress, 1.0, "done");
  return out;
}

} // namespace tactile::gen
