// Vertex groups and self-contact detection on analytic box characters.
#include "retarget/contacts/self_contacts.h"
#include "retarget/contacts/vertex_groups.h"
#include "tests/contacts/bodies.h"
#include "tests/support.h"

#include "engine/core/error.h"

#include <catch2/catch.hpp>

using namespace tactile;
using namespace tactile::test;

namespace {

// A 1.38 m box character (the paper's reference height, so thresholds are unscaled): a torso
// box (Spine1), a leg box (LeftUpLeg), a left hand box whose inner face is `gap` off the
// torso's +X face (negative: pressed in), a left forearm box overlapping the hand by 1 cm, and
// a right hand box far away.
struct BoxScene {
  Character c;
  CanonRig rig;
  uint32_t hand_first = 0, hand_end = 0, torso_first = 0, torso_end = 0;
};

BoxScene box_scene(float gap) {
  BoxScene s;
  s.c.name = "boxes";
  s.c.source_path = "boxes";
  s.c.skeleton = body_skeleton(BodyShape{1.38f});
  s.torso_first =
      add_box(s.c, Vec3(-0.15f, 0.9f, -0.1f), Vec3(0.15f, 1.38f, 0.1f), ci(Canon::Spine1), 3);
  s.torso_end = uint32_t(s.c.mesh.positions.size());
  add_box(s.c, Vec3(0.05f, 0.0f, -0.06f), Vec3(0.14f, 0.85f, 0.06f), ci(Canon::LeftUpLeg));
  const float x0 = 0.15f + gap;
  s.hand_first = add_box(s.c, Vec3(x0, 1.1f, -0.025f), Vec3(x0 + 0.08f, 1.13f, 0.025f),
                         ci(Canon::LeftHand), 2);
  s.hand_end = uint32_t(s.c.mesh.positions.size());
  add_box(s.c, Vec3(x0 + 0.07f, 1.1f, -0.02f), Vec3(x0 + 0.3f, 1.13f, 0.02f),
          ci(Canon::LeftForeArm));
  add_box(s.c, Vec3(-0.7f, 1.1f, -0.025f), Vec3(-0.62f, 1.13f, 0.025f), ci(Canon::RightHand));
  finish_character(s.c);
  s.rig = build_canon_rig(s.c, body_map());
  return s;
}

std::vector<Vec3> zeros(const Character& c) {
  return std::vector<Vec3>(c.mesh.positions.size(), Vec3::Zero());
}

} // namespace

TEST_CASE("vertex groups: weight >= 0.5 per canonical owner, triangles of the group",
          "[contacts]") {
  CylinderBody b = make_cylinder_body(BodyShape{});
  CanonRig rig = build_canon_rig(b.character, b.map);
  VertexGroups g = build_vertex_groups(rig, b.character.mesh.triangles);
  const int lh = ci(Canon::LeftHand), lfa = ci(Canon::LeftForeArm);
  // The hand part blends into the finger joint (owned by the hand): every hand-part vertex is
  // in the hand group, even at the tip where the finger joint takes 0.4.
  int hand_part = -1, forearm_part = -1;
  for (int p = 0; p < int(b.parts.size()); ++p) {
    if (b.parts[p].joint == lh) hand_part = p;
    if (b.parts[p].joint == lfa) forearm_part = p;
  }
  REQUIRE(hand_part >= 0);
  REQUIRE(forearm_part >= 0);
  int hand_part_vertices = 0, forearm_mid = 0;
  for (size_t v = 0; v < b.params.size(); ++v) {
    if (b.params[v].part == hand_part) {
      ++hand_part_vertices;
      CHECK(g.vertex_group[v] == lh);
    }
    // Mid-forearm vertices have 0.6 on the twist joint and 0.4 on the forearm: their owner is
    // the forearm, so they are in its group.
    if (b.params[v].part == forearm_part && b.params[v].t > 0.4f && b.params[v].t < 0.6f) {
      ++forearm_mid;
      CHECK(g.vertex_group[v] == lfa);
    }
  }
  CHECK(hand_part_vertices > 0);
  CHECK(forearm_mid > 0);
  CHECK(int(g.vertices[lh].size()) == hand_part_vertices);
  // Group triangles are exactly those with three group vertices.
  for (size_t t = 0; t < b.character.mesh.triangles.size(); ++t) {
    const auto& tri = b.character.mesh.triangles[t];
    bool all = g.vertex_group[tri[0]] == g.vertex_group[tri[1]] &&
               g.vertex_group[tri[1]] == g.vertex_group[tri[2]] && g.vertex_group[tri[0]] >= 0;
    CHECK(g.triangle_group[t] == (all ? g.vertex_group[tri[0]] : -1));
  }
  // Without the owner rule the twist weights would split the forearm; the canonical weights
  // carry the whole 1.0.
  auto w = canonical_weights(rig);
  for (size_t v = 0; v < b.params.size(); ++v)
    if (b.params[v].part == forearm_part && b.params[v].t > 0.4f && b.params[v].t < 0.6f)
      CHECK(w[v][lfa] == Approx(1.0f));
  CHECK(group_name(lh) == "LeftHand");
  CHECK(group_name(-1) == "none");
  CHECK_THROWS_AS(build_vertex_groups(rig, b.character.mesh.triangles, 0.0f), Error);
}

TEST_CASE("self-contacts: hand box pressed into the torso is a contact of the right parts",
          "[contacts]") {
  BoxScene s = box_scene(-0.02f);
  SelfContactDetector det(s.c, s.rig);
  REQUIRE(det.scale() == Approx(1.0f).epsilon(1e-4));
  auto pos = s.c.mesh.positions;
  // The hand moves fast into the torso (+X = away... here -X, into it), the torso is still:
  // the velocity test fails, the intersection (gap 0) makes it a contact.
  auto vel = zeros(s.c);
  for (uint32_t v = s.hand_first; v < s.hand_end; ++v)
    vel[v] = Vec3(-1.0f, 0, 0);
  auto contacts = det.detect(pos, vel);
  REQUIRE(contacts.size() == 1);
  const SelfContact& c = contacts[0];
  CHECK(c.hand == ci(Canon::LeftHand));
  CHECK(c.other == ci(Canon::Spine1));
  CHECK(c.intersecting);
  CHECK(c.gap == 0.0f);
  CHECK(c.cosine == Approx(0.0f));
  REQUIRE(c.pairs.size() == 3);
  for (const auto& p : c.pairs) {
    CHECK(p.hand >= s.hand_first);
    CHECK(p.hand < s.hand_end);
    CHECK(p.other >= s.torso_first);
    CHECK(p.other < s.torso_end);
    CHECK(p.distance == Approx((pos[p.hand] - pos[p.other]).norm()));
  }
  CHECK(c.pairs[0].distance <= c.pairs[1].distance);
  CHECK(c.pairs[1].distance <= c.pairs[2].distance);
  CHECK(c.vertex_gap == Approx(c.pairs[0].distance));

  // The paper's literal vertex-to-vertex gap: the box vertices are centimetres apart, so the
  // same fast pass-through is rejected, and accepted again when hand and torso move together.
  SelfContactSettings literal;
  literal.gap_measure = SelfContactSettings::GapMeasure::Vertices;
  SelfContactDetector det2(s.c, s.rig, literal);
  CHECK(det2.detect(pos, vel).empty());
  auto cands = det2.candidates(pos, vel);
  REQUIRE(cands.size() == 1);
  CHECK_FALSE(cands[0].accepted);
  auto together = vel;
  for (uint32_t v = s.torso_first; v < s.torso_end; ++v)
    together[v] = Vec3(-1.0f, 0, 0);
  auto moving = det2.detect(pos, together);
  REQUIRE(moving.size() == 1);
  CHECK(moving[0].cosine == Approx(1.0f));
}

TEST_CASE("self-contacts: separated hand gives no contact", "[contacts]") {
  BoxScene s = box_scene(0.10f);
  SelfContactDetector det(s.c, s.rig);
  auto pos = s.c.mesh.positions;
  CHECK(det.candidates(pos, zeros(s.c)).empty());
  // 1.5 cm: beyond the 0.3 cm proximity radius.
  BoxScene s2 = box_scene(0.015f);
  SelfContactDetector det2(s2.c, s2.rig);
  CHECK(det2.candidates(s2.c.mesh.positions, zeros(s2.c)).empty());
}

TEST_CASE("self-contacts: a hand resting 1 mm off the torso is a proximity contact", "[contacts]") {
  BoxScene s = box_scene(0.001f);
  SelfContactDetector det(s.c, s.rig);
  auto pos = s.c.mesh.positions;
  auto vel = zeros(s.c);
  // The hand slides along the torso (velocities disagree): still a contact through the gap.
  for (uint32_t v = s.hand_first; v < s.hand_end; ++v)
    vel[v] = Vec3(0, 0.5f, 0);
  auto contacts = det.detect(pos, vel);
  REQUIRE(contacts.size() == 1);
  CHECK_FALSE(contacts[0].intersecting);
  CHECK(contacts[0].gap == Approx(0.001f).margin(1e-5));
  CHECK(contacts[0].other == ci(Canon::Spine1));
}

TEST_CASE("self-contacts: between touch and proximity distance the velocities decide",
          "[contacts]") {
  BoxScene s = box_scene(0.0025f); // 2.5 mm: a candidate (< 3 mm), not touching (> 2 mm)
  SelfContactDetector det(s.c, s.rig);
  auto pos = s.c.mesh.positions;
  auto vel = zeros(s.c);
  // Both at rest: at rest together counts as moving together.
  CHECK(det.detect(pos, vel).size() == 1);
  // The hand moves, the torso is at rest: not a contact.
  for (uint32_t v = s.hand_first; v < s.hand_end; ++v)
    vel[v] = Vec3(0, 0.5f, 0);
  auto c = det.candidates(pos, vel);
  REQUIRE(c.size() == 1);
  CHECK_FALSE(c[0].accepted);
  CHECK(c[0].cosine == Approx(0.0f));
  // Both move the same way (the hand rides on the body): a contact.
  for (auto& v : vel)
    v = Vec3(0.3f, 0.5f, 0.0f);
  c = det.detect(pos, vel);
  REQUIRE(c.size() == 1);
  CHECK(c[0].cosine == Approx(1.0f));
  // Opposite directions: cosine -1.
  for (uint32_t v = s.hand_first; v < s.hand_end; ++v)
    vel[v] = Vec3(-0.3f, -0.5f, 0.0f);
  c = det.candidates(pos, vel);
  REQUIRE(c.size() == 1);
  CHECK(c[0].cosine == Approx(-1.0f));
  CHECK_FALSE(c[0].accepted);
}

TEST_CASE("self-contacts: the hand's own forearm is excluded unless asked for", "[contacts]") {
  BoxScene s = box_scene(0.10f); // hand away from the torso; it overlaps its forearm box
  SelfContactDetector det(s.c, s.rig);
  CHECK(det.detect(s.c.mesh.positions, zeros(s.c)).empty());
  SelfContactSettings all;
  all.exclude_own_forearm = false;
  SelfContactDetector det2(s.c, s.rig, all);
  auto c = det2.detect(s.c.mesh.positions, zeros(s.c));
  REQUIRE(c.size() == 1);
  CHECK(c[0].other == ci(Canon::LeftForeArm));
}

TEST_CASE("self-contacts: thresholds scale with the character height", "[contacts]") {
  // The same scene twice as large: a 1.5 mm gap at 1.38 m is a touch; scaled by 2 (3 mm at
  // 2.76 m) it is still one, while 3 mm at 1.38 m is not a touch.
  BoxScene s = box_scene(0.003f);
  SelfContactDetector det(s.c, s.rig);
  auto pos = s.c.mesh.positions;
  auto vel = zeros(s.c);
  for (uint32_t v = s.hand_first; v < s.hand_end; ++v)
    vel[v] = Vec3(0, 0.5f, 0);
  CHECK(det.detect(pos, vel).empty());
  BoxScene big = box_scene(0.0015f);
  for (auto& p : big.c.mesh.positions)
    p *= 2.0f;
  for (int j = 0; j < big.c.skeleton.size(); ++j)
    big.c.skeleton.rest[j].translation *= 2.0f;
  finish_character(big.c);
  big.rig = build_canon_rig(big.c, body_map());
  SelfContactDetector det2(big.c, big.rig);
  CHECK(det2.scale() == Approx(2.0f).epsilon(1e-4));
  auto vel2 = zeros(big.c);
  for (uint32_t v = big.hand_first; v < big.hand_end; ++v)
    vel2[v] = Vec3(0, 1.0f, 0);
  CHECK(det2.detect(big.c.mesh.positions, vel2).size() == 1);
}

TEST_CASE("self-contacts over a motion: the frames where the hand is pressed in", "[contacts]") {
  BoxScene s = box_scene(0.10f);
  // Move the hand (and forearm, its parent chain follows) by translating the LeftHand joint:
  // frames 10..19 push the hand 12 cm towards the torso (2 cm inside), others leave it out.
  const Skeleton& sk = s.c.skeleton;
  Motion m = make_motion(sk, 30, 30.0f, [&](int f, std::vector<Transform>& local) {
    if (f >= 10 && f < 20) local[ci(Canon::LeftHand)].translation.x() -= 0.12f;
  });
  auto frames = detect_self_contacts(s.c, s.rig, m);
  REQUIRE(frames.size() == 30);
  for (int f = 0; f < 30; ++f) {
    INFO("frame " << f);
    bool expected = f >= 10 && f < 20;
    CHECK(frames[f].empty() == !expected);
    if (expected && !frames[f].empty()) CHECK(frames[f][0].other == ci(Canon::Spine1));
  }
}

TEST_CASE("self-contacts: bad input", "[contacts]") {
  BoxScene s = box_scene(0.1f);
  Character no_mesh = s.c;
  no_mesh.mesh = Mesh{};
  CHECK_THROWS_WITH(SelfContactDetector(no_mesh, CanonRig{}),
                    Catch::Contains("source needs a mesh"));
  SelfContactSettings bad;
  bad.proximity_distance = 0.001f; // below touch
  CHECK_THROWS_AS(SelfContactDetector(s.c, s.rig, bad), Error);
  SelfContactDetector det(s.c, s.rig);
  std::vector<Vec3> few(3, Vec3::Zero());
  CHECK_THROWS_AS(det.detect(few, few), Error);
  // A character without hand weights.
  BoxScene h = s;
  for (auto& j : h.c.skin.joints)
    j[0] = ci(Canon::Spine1);
  h.rig = build_canon_rig(h.c, body_map());
  CHECK_THROWS_WITH(SelfContactDetector(h.c, h.rig), Catch::Contains("no hand vertex group"));
}
