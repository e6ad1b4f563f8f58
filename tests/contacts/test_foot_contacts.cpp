// Foot contacts: thresholds, frame-rate handling, the sliding-window fill, and the motion path.
#include "retarget/contacts/foot_contacts.h"
#include "tests/contacts/bodies.h"
#include "tests/support.h"

#include "engine/core/error.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace tactile;
using namespace tactile::test;

namespace {

// A synthetic walk at 30 fps on a 1.8 m character (thresholds unscaled): each foot alternates
// 15 planted frames and 15 swing frames (3 cm forward per frame, lifted up to 8 cm, back on
// the ground on the last swing frame). The left foot plants first. Heel and toe move together.
struct Walk {
  std::vector<std::array<Vec3, kFootJoints>> pos;
  std::vector<std::array<uint8_t, kFootJoints>> planted; // ground truth
};

Walk synthetic_walk(int frames, const FootRig& rig, int sub = 1) {
  Walk w;
  const int n = frames * sub;
  w.pos.resize(n);
  w.planted.resize(n);
  for (int side = 0; side < 2; ++side) {
    float x = 0;
    for (int f = 0; f < frames; ++f) {
      int phase = (f / 15 + side) % 2; // 0: planted, 1: swing
      int s = f % 15;
      for (int k = 0; k < sub; ++k) {
        // Sub-frames interpolate the swing step (used for the 120 fps version).
        float xs = phase ? x + 0.03f * float(k + 1) / sub : x;
        float ss = float(s) + float(k + 1) / sub - 1.0f;
        float lift = phase ? 0.08f * std::sin(float(M_PI) * std::max(0.0f, ss) / 14.0f) : 0.0f;
        int g = f * sub + k;
        for (int j = 0; j < 2; ++j) {
          int idx = 2 * side + j; // heel, toe
          Vec3 base(side ? -0.1f : 0.1f, rig.ground + rig.rest_height[idx], j ? 0.15f : 0.0f);
          w.pos[g][idx] = base + Vec3(0, lift, xs);
          w.planted[g][idx] = phase == 0;
        }
      }
      if (phase) x += 0.03f;
    }
  }
  return w;
}

// (frame, joint) flags that disagree with the walk's ground truth.
int mismatches(const FootContacts& fc, const Walk& w) {
  int wrong = 0;
  for (int f = 0; f < fc.frames(); ++f)
    for (int j = 0; j < kFootJoints; ++j)
      wrong += fc.flags[f][j] != w.planted[f][j];
  return wrong;
}

FootRig walk_rig(float height = 1.8f) {
  FootRig r;
  r.height = height;
  r.ground = 0.0f;
  r.rest_height = {0.08f, 0.03f, 0.08f, 0.03f};
  return r;
}

} // namespace

TEST_CASE("foot contacts: window fill only fills, by majority of 5", "[contacts]") {
  std::vector<uint8_t> a = {1, 1, 0, 1, 1};
  window_fill(a, 5);
  CHECK(a == std::vector<uint8_t>{1, 1, 1, 1, 1});
  std::vector<uint8_t> b = {1, 0, 0, 0, 1};
  window_fill(b, 5);
  CHECK(b == std::vector<uint8_t>{1, 0, 0, 0, 1});
  // Two-frame hole inside a run: filled (each hole frame sees 3 of 5).
  std::vector<uint8_t> c = {1, 1, 1, 0, 0, 1, 1, 1};
  window_fill(c, 5);
  CHECK(c == std::vector<uint8_t>{1, 1, 1, 1, 1, 1, 1, 1});
  // Ends use the clipped window: frame 0 sees frames 0..2.
  std::vector<uint8_t> d = {0, 1, 1, 0, 0, 0};
  window_fill(d, 5);
  CHECK(d == std::vector<uint8_t>{1, 1, 1, 0, 0, 0});
  // Never removes an isolated contact.
  std::vector<uint8_t> e = {0, 0, 1, 0, 0};
  window_fill(e, 5);
  CHECK(e == std::vector<uint8_t>{0, 0, 1, 0, 0});
  std::vector<uint8_t> f = {1, 0, 1};
  window_fill(f, 1);
  CHECK(f == std::vector<uint8_t>{1, 0, 1});
}

TEST_CASE("foot contacts: a synthetic walk gives its plant frames", "[contacts]") {
  FootRig rig = walk_rig();
  Walk w = synthetic_walk(90, rig);
  FootContacts fc = detect_foot_contacts(w.pos, 30.0f, rig);
  REQUIRE(fc.frames() == 90);
  for (int f = 0; f < 90; ++f)
    for (int j = 0; j < kFootJoints; ++j) {
      INFO("frame " << f << " " << foot_joint_name(j));
      CHECK(fc.flags[f][j] == w.planted[f][j]);
    }
  CHECK(fc.contact(0, FootJoint::LeftHeel));
  CHECK_FALSE(fc.contact(0, FootJoint::RightToe));
}

TEST_CASE("foot contacts: toe height, heel without height test", "[contacts]") {
  FootRig rig = walk_rig();
  // Standing still, both feet raised by 2.5 cm (toe: contact) or 4 cm (toe: none); the heel
  // stays in contact whatever its height (the paper's high-heel rule).
  for (float raise : {0.025f, 0.04f}) {
    std::vector<std::array<Vec3, kFootJoints>> pos(10);
    for (auto& p : pos)
      for (int j = 0; j < kFootJoints; ++j)
        p[j] = Vec3(0, rig.rest_height[j] + raise, 0);
    FootContacts fc = detect_foot_contacts(pos, 30.0f, rig);
    for (int f = 0; f < 10; ++f) {
      CHECK(fc.contact(f, FootJoint::LeftHeel));
      CHECK(fc.contact(f, FootJoint::LeftToe) == (raise < 0.03f));
    }
  }
  // Half the height: the toe limit is 1.5 cm, so 2.5 cm is no longer a contact.
  FootRig small = walk_rig(0.9f);
  std::vector<std::array<Vec3, kFootJoints>> pos(5);
  for (auto& p : pos)
    for (int j = 0; j < kFootJoints; ++j)
      p[j] = Vec3(0, small.rest_height[j] + 0.025f, 0);
  CHECK_FALSE(detect_foot_contacts(pos, 30.0f, small).contact(2, FootJoint::LeftToe));
}

TEST_CASE("foot contacts: the displacement limit is a speed, whatever the frame rate",
          "[contacts]") {
  FootRig rig = walk_rig();
  // The same walk sampled at 120 fps: the plant frames are the same instants.
  Walk w = synthetic_walk(60, rig, 4);
  FootContacts fc = detect_foot_contacts(w.pos, 120.0f, rig);
  CHECK(mismatches(fc, w) == 0);
  // With the literal per-frame limit at the clip's rate, a 0.75 cm/frame swing is a "contact".
  FootContactSettings literal;
  literal.reference_fps = 0;
  FootContacts lit = detect_foot_contacts(w.pos, 120.0f, rig, literal);
  CHECK(lit.contact(4 * 20, FootJoint::LeftHeel)); // left swings during frames 15..29 (x4)
  CHECK_FALSE(fc.contact(4 * 20, FootJoint::LeftHeel));
}

TEST_CASE("foot contacts: a one-frame glitch inside a plant is filled", "[contacts]") {
  FootRig rig = walk_rig();
  Walk w = synthetic_walk(30, rig);
  // Frame 7 of the left plant jumps 1.5 cm and comes back: frames 7 and 8 exceed the limit.
  for (int j = 0; j < 2; ++j)
    w.pos[7][j].z() += 0.015f;
  FootContactSettings raw;
  raw.window = 1;
  FootContacts unfilled = detect_foot_contacts(w.pos, 30.0f, rig, raw);
  CHECK_FALSE(unfilled.contact(7, FootJoint::LeftHeel));
  CHECK_FALSE(unfilled.contact(8, FootJoint::LeftHeel));
  FootContacts filled = detect_foot_contacts(w.pos, 30.0f, rig);
  CHECK(filled.contact(7, FootJoint::LeftHeel));
  CHECK(filled.contact(8, FootJoint::LeftHeel));
}

TEST_CASE("foot contacts on a motion: canonical Foot/ToeBase, rest heights", "[contacts]") {
  CylinderBody b = make_cylinder_body(BodyShape{});
  CanonRig rig = build_canon_rig(b.character, b.map);
  const Skeleton& s = b.character.skeleton;
  FootRig fr = foot_rig(rig);
  CHECK(fr.joint[int(FootJoint::LeftHeel)] == ci(Canon::LeftFoot));
  CHECK(fr.joint[int(FootJoint::RightToe)] == ci(Canon::RightToeBase));
  // Standing: all four in contact.
  Motion stand = make_motion(s, 10, 30.0f, nullptr);
  FootContacts a = detect_foot_contacts(s, rig, stand);
  for (int f = 0; f < 10; ++f)
    for (int j = 0; j < kFootJoints; ++j)
      CHECK(a.flags[f][j] == 1);
  // Whole body lifted 10 cm and still: heels in contact (no height test), toes not.
  Motion lifted = make_motion(s, 10, 30.0f, [](int, std::vector<Transform>& l) {
    l[ci(Canon::Hips)].translation.y() += 0.1f;
  });
  FootContacts c = detect_foot_contacts(s, rig, lifted);
  for (int f = 0; f < 10; ++f) {
    CHECK(c.contact(f, FootJoint::LeftHeel));
    CHECK_FALSE(c.contact(f, FootJoint::LeftToe));
  }
  // Sliding forward 2 cm per frame on the ground (60 cm/s): no contact anywhere.
  Motion slide = make_motion(s, 10, 30.0f, [](int f, std::vector<Transform>& l) {
    l[ci(Canon::Hips)].translation.z() += 0.02f * f;
  });
  FootContacts d = detect_foot_contacts(s, rig, slide);
  for (int f = 0; f < 10; ++f)
    for (int j = 0; j < kFootJoints; ++j)
      CHECK(d.flags[f][j] == 0);
}

TEST_CASE("foot contacts: bad input", "[contacts]") {
  FootRig rig = walk_rig();
  std::vector<std::array<Vec3, kFootJoints>> pos(3);
  CHECK_THROWS_AS(detect_foot_contacts(pos, 0.0f, rig), Error);
  FootContactSettings even;
  even.window = 4;
  CHECK_THROWS_AS(detect_foot_contacts(pos, 30.0f, rig, even), Error);
  FootRig flat = rig;
  flat.height = 0;
  CHECK_THROWS_AS(detect_foot_contacts(pos, 30.0f, flat), Error);
  CHECK(
      detect_foot_contacts(std::span<const std::array<Vec3, kFootJoints>>(), 30.0f, rig).frames() ==
      0);
}

TEST_CASE("foot contacts: the fill window spans the same time at any frame rate", "[contacts]") {
  FootContactSettings s;
  CHECK(fill_window_frames(s, 30.0f) == 5);
  CHECK(fill_window_frames(s, 24.0f) == 5);
  CHECK(fill_window_frames(s, 60.0f) == 9);
  CHECK(fill_window_frames(s, 120.0f) == 17);
  CHECK(fill_window_frames(s, 10.0f) == 3);
  FootContactSettings literal = s;
  literal.reference_fps = 0;
  CHECK(fill_window_frames(literal, 120.0f) == 5);
  FootContactSettings off = s;
  off.window = 1;
  CHECK(fill_window_frames(off, 120.0f) == 1);

  // A 1/15 s slip inside a plant at 120 fps (8 samples at 48 cm/s, out and back) is filled as
  // the same slip is at 30 fps (2 frames in a 5-frame window); a 5-sample window at 120 fps
  // (what the fill was before) leaves it a gap.
  FootRig rig = walk_rig();
  Walk w = synthetic_walk(60, rig, 4);
  for (int k = 0; k < 8; ++k) {
    const float out = 0.004f * float(k < 4 ? k + 1 : 7 - k);
    for (int j = 0; j < 2; ++j)
      w.pos[20 + k][j].z() += out;
  }
  FootContacts fc = detect_foot_contacts(w.pos, 120.0f, rig);
  FootContactSettings short_window; // 5 samples at 120 fps, the same speed limit
  short_window.reference_fps = 120.0f;
  short_window.displacement = 0.01f * 30.0f / 120.0f;
  FootContacts old = detect_foot_contacts(w.pos, 120.0f, rig, short_window);
  int filled = 0, gaps = 0;
  for (int f = 20; f < 28; ++f) {
    filled += fc.contact(f, FootJoint::LeftHeel);
    gaps += !old.contact(f, FootJoint::LeftHeel);
  }
  CHECK(filled == 8);
  CHECK(gaps >= 4);
  // The walk's own plants and swings are unchanged by the wider window.
  Walk clean = synthetic_walk(60, rig, 4);
  CHECK(mismatches(detect_foot_contacts(clean.pos, 120.0f, rig), clean) == 0);
}
