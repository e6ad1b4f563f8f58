// The Retargeter on generated characters: identity retargets leave the motion unchanged for
// every method, bad settings are refused, cancellation stops a run, and `optimize` pulls a hand
// that copy pushes into a bulkier body back out; a hidden bone and a contact out of reach.
#include "engine/core/kinematics.h"
#include "engine/generator/body_params.h"
#include "engine/generator/character.h"
#include "engine/generator/motions.h"
#include "engine/geometry/collision.h"
#include "engine/humanoid/humanoid.h"
#include "engine/io/io.h"
#include "retarget/contacts/vertex_groups.h"
#include "retarget/pipeline/retargeter.h"
#include "retarget/torch/frame_inputs.h"
#include "tests/support.h"

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <map>
#include <set>

using namespace tactile;

namespace {

const Character& generated(const std::string& preset) {
  static std::map<std::string, Character> cache;
  auto it = cache.find(preset);
  if (it != cache.end()) return it->second;
  gen::CharacterOptions o;
  o.vertices = 3000;
  Character c = gen::make_character(gen::body_preset(preset), o);
  c.source_path = "generated " + preset;
  return cache.emplace(preset, std::move(c)).first->second;
}

int joint_index(const Skeleton& s, const std::string& name) {
  for (int j = 0; j < s.size(); ++j)
    if (s.names[j] == name) return j;
  FAIL("no joint " << name);
  return -1;
}

Quat about(const Vec3& axis, float degrees) {
  return Quat(Eigen::AngleAxisf(degrees * float(M_PI) / 180.0f, axis.normalized()));
}

/// Arms lowered from the T-pose by `down` degrees (ease in over the clip) with a little elbow
/// bend; the legs stand still. Generated characters have identity rest rotations, so a local
/// rotation is the joint's world rotation relative to the T-pose.
Motion arms_down(const Character& c, int frames, float down) {
  Motion m;
  m.name = "arms-down";
  m.fps = 30;
  m.frames = frames;
  m.joints = c.skeleton.size();
  m.rotations.assign(size_t(frames) * m.joints, Quat::Identity());
  m.translations.resize(size_t(frames) * m.joints);
  const int la = joint_index(c.skeleton, "LeftArm"), ra = joint_index(c.skeleton, "RightArm");
  const int lf = joint_index(c.skeleton, "LeftForeArm"),
            rf = joint_index(c.skeleton, "RightForeArm");
  for (int f = 0; f < frames; ++f) {
    for (int j = 0; j < m.joints; ++j)
      m.translations[size_t(f) * m.joints + j] = c.skeleton.rest[j].translation;
    float s = frames > 1 ? float(f) / float(frames - 1) : 1.0f;
    s = s * s * (3 - 2 * s);
    m.rotations[size_t(f) * m.joints + la] = about(Vec3(0, 0, 1), -down * s);
    m.rotations[size_t(f) * m.joints + ra] = about(Vec3(0, 0, 1), down * s);
    m.rotations[size_t(f) * m.joints + lf] = about(Vec3(0, 1, 0), 10 * s);
    m.rotations[size_t(f) * m.joints + rf] = about(Vec3(0, 1, 0), -10 * s);
  }
  return m;
}

/// Largest joint world-position difference between two motions on one skeleton (metres).
float max_joint_difference(const Skeleton& s, const Motion& a, const Motion& b) {
  REQUIRE(a.frames == b.frames);
  float worst = 0;
  for (int f = 0; f < a.frames; ++f) {
    std::vector<Mat4> wa, wb;
    forward_kinematics(s, a, f, wa);
    forward_kinematics(s, b, f, wb);
    for (int j = 0; j < s.size(); ++j)
      worst = std::max(worst, (wa[j].block<3, 1>(0, 3) - wb[j].block<3, 1>(0, 3)).norm());
  }
  return worst;
}

} // namespace

TEST_CASE("identity retarget leaves the motion unchanged for every method", "[pipeline]") {
  const Character& c = generated("average");
  Motion m = arms_down(c, 12, 45); // hands stay well clear of the body
  Retargeter rt(c, m, c);
  for (Method method : {Method::Copy, Method::CopyIk, Method::Optimize}) {
    RetargetSettings s;
    s.method = method;
    s.iterations = 10;
    RetargetResult r = rt.run(s);
    INFO(method_name(method));
    REQUIRE(r.motion.frames == m.frames);
    CHECK(max_joint_difference(c.skeleton, m, r.motion) < 2e-3f * c.height());
    REQUIRE(r.has_metrics);
    CHECK(r.metrics.position_error < 1e-5);
    CHECK(r.metrics.foot_accuracy == Approx(1.0));
  }
}

TEST_CASE("bad settings are refused before any work", "[pipeline]") {
  const Character& c = generated("average");
  Motion m = arms_down(c, 4, 30);
  Retargeter rt(c, m, c);
  RetargetSettings s;
  s.method = Method::Optimize;
  s.weights.beta = -1;
  CHECK_THROWS_WITH(rt.run(s), Catch::Contains("beta"));
  s.weights.beta = 1;
  s.iterations = 0;
  CHECK_THROWS_WITH(rt.run(s), Catch::Contains("iterations"));
  s.iterations = 30;
  s.weights.sigma = std::nan("");
  CHECK_THROWS_WITH(rt.run(s), Catch::Contains("sigma"));
  CHECK_THROWS_WITH(parse_method("teleport"), Catch::Contains("copy-ik"));
}

TEST_CASE("a progress callback cancels a run", "[pipeline]") {
  const Character& c = generated("average");
  Motion m = arms_down(c, 8, 30);
  Retargeter rt(c, m, c);
  RetargetSettings s;
  s.method = Method::Optimize;
  int calls = 0;
  auto cancel = [&](double, const std::string&) { return ++calls < 3; };
  CHECK_THROWS_AS(rt.run(s, cancel), Cancelled);
}

TEST_CASE("optimize pulls hands out of a bulkier body that copy pushes them into", "[pipeline]") {
  // Arms lowered on the slim source stay clear of its hips; on the bulky target the copied
  // hands sink into the wide hips and belly.
  const Character& slim = generated("slim");
  const Character& bulky = generated("bulky");
  Motion m = arms_down(slim, 6, 80);
  Retargeter rt(slim, m, bulky);
  RetargetSettings copy;
  RetargetResult rc = rt.run(copy);
  RetargetSettings opt;
  opt.method = Method::Optimize;
  RetargetResult ro = rt.run(opt);
  INFO("copy penetration " << rc.metrics.penetration << ", optimize " << ro.metrics.penetration);
  REQUIRE(rc.metrics.penetration > 0);
  // At the default settings (rho = 10 holds the arms near the source pose, step 0.003) the
  // hands come shallower: measured -29 % here.
  CHECK(ro.metrics.penetration < 0.8 * rc.metrics.penetration);
  CHECK(ro.metrics.foot_accuracy >= 0.9);
  // The red overlay's pairs follow the result: per frame, and not the copy's.
  REQUIRE(ro.penetrating.size() == rc.penetrating.size());
  bool differs = false;
  for (size_t f = 0; f < ro.penetrating.size(); ++f)
    differs = differs || ro.penetrating[f].size() != rc.penetrating[f].size();
  CHECK(differs);
  // A larger E_int weight with a larger step pulls them further (the default step 0.003 moves
  // each joint at most ~0.1 rad per frame).
  RetargetSettings pulled = opt;
  pulled.weights.beta = 10;
  pulled.step = 0.01;
  RetargetResult rb = rt.run(pulled);
  INFO("optimize with beta 10, step 0.01: " << rb.metrics.penetration);
  CHECK(rb.metrics.penetration < 0.6 * rc.metrics.penetration);
}

TEST_CASE("the figures are measured the same whatever the energy's sigma and geodesic weights",
          "[pipeline]") {
  // `copy` does not use the energy: its figures must not move with E_int's settings (they did:
  // --geodesic off scored a copy 5x more penetrating, as if the measure were the knob).
  const Character& slim = generated("slim");
  const Character& bulky = generated("bulky");
  Motion m = arms_down(slim, 6, 80);
  Retargeter rt(slim, m, bulky);
  const RetargetResult base = rt.run(RetargetSettings{});
  REQUIRE(base.metrics.penetration > 0);
  RetargetSettings other;
  other.weights.geodesic = false;
  other.weights.sigma = 0.25;
  const RetargetResult r = rt.run(other);
  CHECK(r.metrics.penetration == base.metrics.penetration);
  CHECK(r.metrics.penetration_rate == base.metrics.penetration_rate);
  CHECK(r.metrics.foot_accuracy == base.metrics.foot_accuracy);
  // The energy itself does use them: optimize moves differently.
  other.method = Method::Optimize;
  RetargetSettings opt;
  opt.method = Method::Optimize;
  CHECK(rt.run(other).metrics.penetration != rt.run(opt).metrics.penetration);
}

TEST_CASE("solve_frame re-solves one frame like the run", "[pipeline]") {
  const Character& c = generated("average");
  Motion m = arms_down(c, 5, 30);
  Retargeter rt(c, m, c);
  RetargetSettings s;
  RetargetResult r = rt.run(s);
  CanonPose p = rt.solve_frame(s, 3, &r.poses[2], r.poses[2]);
  for (int k = 0; k < kCanonCount; ++k)
    CHECK(p.local[k].angularDistance(r.poses[3].local[k]) < 1e-5f);
}

TEST_CASE("a clip that scales the hips to 0 retargets like the clip without scales", "[pipeline]") {
  // glTF clips hide parts by scaling a bone to 0; the rotations read from such a frame's world
  // matrices were garbage (the copy stood upside down). Scale animation is not retargeted.
  const Character& c = generated("average");
  const Character& bulky = generated("bulky");
  const Motion plain = arms_down(c, 8, 60);
  Motion hidden = plain;
  hidden.scales.assign(size_t(hidden.frames) * hidden.joints, Vec3::Ones());
  const int hips = joint_index(c.skeleton, "Hips");
  for (int f = 3; f <= 5; ++f)
    hidden.scales[size_t(f) * hidden.joints + hips] = Vec3::Zero();
  Retargeter ra(c, plain, bulky), rb(c, hidden, bulky);
  CHECK(ra.warnings().empty());
  REQUIRE(rb.warnings().size() == 1);
  CHECK_THAT(rb.warnings()[0], Catch::Contains("Hips") && Catch::Contains("3 of 8 frames"));
  for (Method method : {Method::Copy, Method::Optimize}) {
    RetargetSettings s;
    s.method = method;
    s.iterations = 10;
    const RetargetResult a = ra.run(s), b = rb.run(s);
    INFO(method_name(method));
    CHECK(max_joint_difference(bulky.skeleton, a.motion, b.motion) < 1e-6f);
    CHECK(b.metrics.foot_accuracy == a.metrics.foot_accuracy);
    CHECK(b.metrics.penetration == Approx(a.metrics.penetration));
  }
}

TEST_CASE("a contact out of reach for the target's proportions slides to where its hand is",
          "[pipeline]") {
  // The Quaternius Monk's huge gloved hands rest on its thighs near the knees; on the male base
  // mesh the matching thigh point is about 40 cm below the hand. Enforcing it made optimize bend
  // the whole body over (position error against copy 0.062, session 7's table); dropping it
  // left the hands in the air (contact error 0.216). The contact slides to the thigh point
  // nearest to the hand (reach_gate.h): the arms come in, the body stays upright.
  REQUIRE_SHARED_DATA();
  const Asset monk = load_asset(test::data_path("characters/quaternius_rpg_monk/Monk.gltf"));
  const Asset male = load_asset(test::data_path("characters/male_base_mesh/male_base_mesh.glb"));
  Retargeter rt(monk.character, select_clip(monk, "Idle"), male.character);
  bool said = false;
  for (const std::string& w : rt.warnings())
    said |= w.find("LeftHand-LeftUpLeg") != std::string::npos &&
            w.find("nearest point of the same part") != std::string::npos;
  CHECK(said);
  RetargetSettings s;
  s.method = Method::Copy;
  const RetargetResult copy = rt.run(s);
  s.method = Method::Optimize;
  s.iterations = 10;
  const RetargetResult r = rt.run(s);
  CHECK(r.metrics.foot_accuracy == 1.0);
  CHECK(r.metrics.position_error < 2e-3); // against copy: the body stays upright
  // The slid pairs are what the metric measures: the copy's hands are 10-12 % of the height
  // off the thighs, the optimised ones touch.
  CHECK(copy.metrics.contact_error > 0.08);
  CHECK(r.metrics.contact_error < 0.3 * copy.metrics.contact_error);
  // The metrics say why they measure other pairs than the correspondence's (tactile metrics
  // prints this).
  REQUIRE(r.metrics.contact_notes.size() == 1);
  CHECK(r.metrics.contact_notes[0].find("nearest point of the same part") != std::string::npos);
  // The hips barely move: the hands came to the thighs by the arms.
  const CanonWorld a = canon_fk(rt.target_rig(), copy.poses[40]);
  const CanonWorld b = canon_fk(rt.target_rig(), r.poses[40]);
  CHECK((a.pos[ci(Canon::Hips)] - b.pos[ci(Canon::Hips)]).norm() < 0.02f * rt.target_rig().height);
  CHECK((a.pos[ci(Canon::Head)] - b.pos[ci(Canon::Head)]).norm() < 0.05f * rt.target_rig().height);
}

TEST_CASE("a planted foot stays where it was planted", "[pipeline]") {
  // hands-on-hips onto the slim character with network+eso: the hands' pull (lambda 1000) moved
  // the whole body ~0.2 mm per ESO step and the paper's E_foot (velocity against frame t-1)
  // priced a creep of 1.6 mm per frame at nearly nothing: the planted feet slid 6.5 cm over the
  // contact (foot accuracy still 1.0: too slow for the detector). With the feet's anchors
  // (EnergyWeights::foot_anchor) a planted foot is measured from where it was planted, moved
  // as the source's foot moved.
  const Asset src = load_asset(test::source_path("assets/motions/hands-on-hips.glb"));
  const Asset slim = load_asset(test::source_path("assets/characters/slim.glb"));
  Retargeter rt(src.character, select_clip(src, ""), slim.character);
  const CanonRig& rig = rt.target_rig();
  const auto& flags = rt.contacts().feet.flags;
  const float ratio = leg_ratio(rt.source_rig(), rig);
  // Largest horizontal distance of a foot joint from where its ground contact began, beyond
  // what the source's own foot moved (scaled by the leg ratio) over the same frames.
  auto largest_slide = [&](const RetargetResult& r) {
    float worst = 0;
    std::array<Vec3, 4> start{}, source_start{};
    for (size_t t = 0; t < r.poses.size(); ++t) {
      const CanonWorld w = canon_fk(rig, r.poses[t]);
      const CanonWorld sw = canon_fk(rt.source_rig(), rt.source_poses()[t]);
      for (int f = 0; f < 4; ++f) {
        if (!flags[t][f]) continue;
        const Vec3 p = w.pos[ci(kFootCanonJoints[f])];
        const Vec3 q = ratio * sw.pos[ci(kFootCanonJoints[f])];
        if (t == 0 || !flags[t - 1][f]) start[f] = p, source_start[f] = q;
        const Vec3 d = (p - start[f]) - (q - source_start[f]);
        worst = std::max(worst, std::hypot(d.x(), d.z()));
      }
    }
    return worst;
  };
  RetargetSettings s;
  s.method = Method::NetworkEso;
  // The paper's E_weak (root weight 1), under which the body slid: the default root weight
  // (1000) holds the hips near the copy's path by itself (the next test).
  s.weights.root_weight = 1;
  const RetargetResult anchored = rt.run(s);
  s.weights.foot_anchor = false;
  const RetargetResult paper = rt.run(s);
  const float a = largest_slide(anchored), p = largest_slide(paper);
  INFO("largest slide of a planted foot: anchored " << a << " m, paper's E_foot " << p << " m");
  CHECK(a < 0.015f);
  CHECK(p > 0.008f); // the shipped network: 2.5 mm and 1.0 cm (2.4 cm before the onset steps)
  CHECK(p > 3 * a);
  CHECK(anchored.metrics.foot_accuracy == 1.0);
}

TEST_CASE("the root weight holds the root on the copy's path", "[pipeline]") {
  // hands-on-knees onto the slim character with network+eso: at E_weak's paper weight (1) a
  // centimetre of root drift costs 1e-4 and the contacts' pull moved the whole body off the
  // copy's root path (which is the ground truth's on the generated cases); at the default
  // (EnergyWeights::root_weight, 1000) it stays within a few millimetres.
  const Asset src = load_asset(test::source_path("assets/motions/hands-on-knees.glb"));
  const Asset slim = load_asset(test::source_path("assets/characters/slim.glb"));
  Retargeter rt(src.character, select_clip(src, ""), slim.character);
  auto largest_offset = [&](const RetargetResult& r) {
    float worst = 0;
    for (size_t t = 0; t < r.poses.size(); ++t)
      worst = std::max(worst, (r.poses[t].hips - rt.copy_poses()[t].hips).norm());
    return worst;
  };
  RetargetSettings s;
  s.method = Method::NetworkEso;
  REQUIRE(s.weights.root_weight == 1000);
  const float held = largest_offset(rt.run(s));
  s.weights.root_weight = 1;
  const float paper = largest_offset(rt.run(s));
  INFO("largest hips offset from the copy's: root weight 1000 " << held << " m, 1 " << paper
                                                                << " m");
  CHECK(held < 0.005f);
  CHECK(paper > 2 * held);
}

TEST_CASE("the red overlay shows the pairs the penetration figure counts, not elbow creases",
          "[pipeline]") {
  const Character& c = generated("average");
  const CanonRig rig = build_canon_rig(c, map_humanoid(c.skeleton));
  // The left elbow folded 155 degrees: the forearm's and the upper arm's triangles cross at the
  // crease (parent and child bones: never tested by E_int and the metric).
  CanonPose p;
  p.hips = rig.rest_pos[ci(Canon::Hips)];
  p.local[ci(Canon::LeftForeArm)] = Quat(Eigen::AngleAxisf(2.7f, Vec3::UnitY()));
  std::vector<Vec3> pos;
  canon_skin(rig, canon_fk(rig, p), pos);
  const std::vector<int> owner = dominant_triangle_owners(rig, c.mesh.triangles);
  auto crease = [&](const std::vector<TrianglePair>& pairs) {
    int n = 0;
    for (const auto& [a, b] : pairs) {
      const std::set<int> o = {owner[a], owner[b]};
      n += o == std::set<int>{ci(Canon::LeftArm), ci(Canon::LeftForeArm)};
    }
    return n;
  };
  CollisionDetector every(c.mesh); // every pair but the bind pose's (the overlay before)
  every.update(c.mesh.positions);
  every.set_excluded_pairs(every.intersecting());
  const std::vector<TrianglePair> all = penetrating_pairs(every, pos);
  auto overlay = overlay_detector(c.mesh, rig);
  const std::vector<TrianglePair> shown = penetrating_pairs(*overlay, pos);
  INFO("every pair: " << all.size() << " (crease " << crease(all) << "), shown " << shown.size());
  REQUIRE(crease(all) > 0);
  CHECK(crease(shown) == 0);
  CHECK(shown.size() < all.size());
}

TEST_CASE("an IK rig's feet under the root: a copy onto itself keeps every foot contact",
          "[pipeline]") {
  REQUIRE_SHARED_DATA();
  // The Quaternius Monk's Foot.L / Foot.R hang from Root, not from the shins: the aligned rest
  // must carry them with the shins' swing, or the copy's feet (placed by canonical FK) sit off
  // the source's (foot accuracy 0.957 on its own walk before).
  const Asset monk = load_asset(test::data_path("characters/quaternius_rpg_monk/Monk.gltf"));
  const Motion walk = gen::make_motion(monk.character, "walk").motion;
  Retargeter rt(monk.character, walk, monk.character);
  RetargetSettings s;
  s.method = Method::Copy;
  const RetargetResult r = rt.run(s);
  REQUIRE(r.has_metrics);
  CHECK(r.metrics.position_error < 1e-8);
  CHECK(r.metrics.foot_accuracy == Approx(1.0));
  CHECK(max_joint_difference(monk.character.skeleton, walk, r.motion) <
        1e-3f * monk.character.height());
}
