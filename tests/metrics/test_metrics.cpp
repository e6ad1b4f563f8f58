// The evaluation metrics on hand-made cases with known answers.
#include "retarget/metrics/metrics.h"
#include "retarget/metrics/penetration_rate.h"
#include "tests/contacts/bodies.h"
#include "tests/support.h"

#include "engine/core/error.h"
#include "engine/core/kinematics.h"
#include "engine/humanoid/humanoid.h"
#include "engine/io/io.h"
#include "retarget/metrics/penetration_pairs.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <numeric>

using namespace tactile;
using namespace tactile::test;

namespace {

struct Setup {
  CylinderBody src, tgt;
  CanonRig rs, rt;
  Setup(const BodyShape& a, const BodyShape& b)
      : src(make_cylinder_body(a)), tgt(make_cylinder_body(b)) {
    rs = build_canon_rig(src.character, src.map);
    rt = build_canon_rig(tgt.character, tgt.map);
  }
  MetricsCase in(const Motion& sm, const Motion& result) const {
    MetricsCase c;
    c.source = &src.character;
    c.source_rig = &rs;
    c.source_motion = &sm;
    c.target = &tgt.character;
    c.target_rig = &rt;
    c.result = &result;
    return c;
  }
};

MetricsSettings fast() {
  MetricsSettings s;
  s.geodesic_landmarks = 32;
  return s;
}

// Arms swing up and down, the hips travel forward: a motion with no self-contact.
Motion wave(const Skeleton& s, int frames) {
  return make_motion(s, frames, 30.0f, [](int f, std::vector<Transform>& l) {
    float a = 0.6f * std::sin(0.3f * f);
    l[ci(Canon::LeftArm)].rotation = Quat(Eigen::AngleAxisf(a, Vec3::UnitZ()));
    l[ci(Canon::RightForeArm)].rotation = Quat(Eigen::AngleAxisf(-a, Vec3::UnitY()));
    l[ci(Canon::Hips)].translation.z() += 0.01f * f;
    l[ci(Canon::Head)].rotation = Quat(Eigen::AngleAxisf(a, Vec3::UnitY()));
  });
}

Motion copy_result(const Setup& s, const Motion& sm) {
  auto poses = canon_poses_from_motion(s.src.character.skeleton, s.rs, sm);
  return motion_from_canon(s.tgt.character.skeleton, s.rt, copy_canon_poses(s.rs, s.rt, poses),
                           sm.fps, "copy");
}

} // namespace

TEST_CASE("metrics: copy vs copy has zero position error; separated parts do not penetrate",
          "[metrics]") {
  Setup s(BodyShape{1.75f}, BodyShape{1.6f, 1.2f, 0.9f, 1.1f, 9, 14});
  Motion sm = wave(s.src.character.skeleton, 20);
  Motion result = copy_result(s, sm);
  Metrics m = compute_metrics(s.in(sm, result), fast());
  CHECK(m.frames == 20);
  CHECK(m.position_error == Approx(0.0).margin(1e-9));
  CHECK(m.penetration == 0.0);
  CHECK(m.penetration_rate == 0.0);
  CHECK(m.contact_frames == 0);
  CHECK(std::isnan(m.contact_error));
  REQUIRE(m.position_error_per_frame.size() == 20);
  for (double e : m.penetration_per_frame)
    CHECK(e == 0.0);

  // Every joint offset by 5 cm: error = 0.05^2 / nkn_height in every frame.
  Motion shifted = result;
  for (int f = 0; f < shifted.frames; ++f)
    shifted.translation(f, ci(Canon::Hips)).x() += 0.05f;
  Metrics off = compute_metrics(s.in(sm, shifted), fast());
  CHECK(off.position_error == Approx(0.0025 / s.rt.nkn_height).epsilon(1e-3));
}

TEST_CASE("metrics: position error against a ground-truth reference", "[metrics]") {
  Setup s(BodyShape{1.75f}, BodyShape{1.6f, 1.2f, 0.9f, 1.1f, 9, 14});
  Motion sm = wave(s.src.character.skeleton, 20);
  Motion result = copy_result(s, sm);
  // The ground truth: the copy with the hips 4 cm to the side. The copy is then 4 cm off at
  // every joint, and the reference itself has no error.
  Motion truth = result;
  for (int f = 0; f < truth.frames; ++f)
    truth.translation(f, ci(Canon::Hips)).x() += 0.04f;
  MetricsCase in = s.in(sm, result);
  in.reference = &truth;
  Metrics m = compute_metrics(in, fast());
  CHECK(m.position_from_reference);
  CHECK(m.position_error == Approx(0.0016 / s.rt.nkn_height).epsilon(1e-3));
  for (int k = 0; k < kCanonCount; ++k)
    CHECK(m.position_distance_per_joint[k] == Approx(0.04).epsilon(1e-3));
  auto j = metrics_to_json(m);
  CHECK(j["position_reference"] == "reference");
  CHECK(j["position_distance_per_joint"]["LeftHand"].get<double>() == Approx(0.04).epsilon(1e-3));
  MetricsCase self = s.in(sm, truth);
  self.reference = &truth;
  CHECK(compute_metrics(self, fast()).position_error == Approx(0.0).margin(1e-9));
  CHECK(metrics_to_json(compute_metrics(s.in(sm, result), fast()))["position_reference"] == "copy");

  // A reference at another rate is resampled; a shorter one or another skeleton is refused.
  Motion truth60 = resample(truth, 60.0f);
  in.reference = &truth60;
  CHECK(compute_metrics(in, fast()).position_error ==
        Approx(0.0016 / s.rt.nkn_height).epsilon(2e-3));
  Motion short_truth = make_motion(s.tgt.character.skeleton, 10, 30.0f, nullptr);
  in.reference = &short_truth;
  CHECK_THROWS_WITH(compute_metrics(in, fast()), Catch::Contains("not the same clip"));
  Motion other = truth;
  other.joints = 3;
  in.reference = &other;
  CHECK_THROWS_WITH(compute_metrics(in, fast()), Catch::Contains("reference motion has 3 joints"));
}

TEST_CASE("metrics: an arm swung through the torso penetrates", "[metrics]") {
  Setup s(BodyShape{1.75f}, BodyShape{1.75f});
  const Skeleton& sk = s.src.character.skeleton;
  Motion sm = make_motion(sk, 4, 30.0f, nullptr);
  // The left arm turned 180 degrees about +Y points through the chest.
  Motion result = make_motion(sk, 4, 30.0f, [](int f, std::vector<Transform>& l) {
    if (f >= 2)
      l[ci(Canon::LeftArm)].rotation = Quat(Eigen::AngleAxisf(float(M_PI), Vec3::UnitY()));
  });
  Metrics m = compute_metrics(s.in(sm, result), fast());
  CHECK(m.penetration_per_frame[0] == 0.0);
  CHECK(m.penetration_per_frame[1] == 0.0);
  CHECK(m.penetration_per_frame[2] > 0.0);
  CHECK(m.penetration_rate_per_frame[0] == 0.0);
  CHECK(m.penetration_rate_per_frame[2] > 0.0);
  CHECK(m.penetration == Approx((m.penetration_per_frame[2] + m.penetration_per_frame[3]) / 4));
  // Foot contacts are untouched by the arm: accuracy 1.
  CHECK(m.foot_accuracy == 1.0);
  // The split by part pairs sums to the figure, largest first, and every pair holds a left arm
  // part (the only thing that moved); the JSON carries it with the shares.
  REQUIRE_FALSE(m.penetration_by_parts.empty());
  double sum = 0;
  for (size_t i = 0; i < m.penetration_by_parts.size(); ++i) {
    const PartPairPenetration& p = m.penetration_by_parts[i];
    sum += p.penetration;
    CHECK(p.a <= p.b);
    if (i > 0) CHECK(p.penetration <= m.penetration_by_parts[i - 1].penetration);
    const std::string parts =
        std::string(penetration_part_name(p.a)) + "-" + penetration_part_name(p.b);
    INFO(parts);
    CHECK((parts.find("LeftArm") != std::string::npos ||
           parts.find("LeftForeArm") != std::string::npos ||
           parts.find("LeftHand") != std::string::npos));
  }
  CHECK(sum == Approx(m.penetration).epsilon(1e-9));
  const auto j = metrics_to_json(m);
  REQUIRE(j["penetration_by_parts"].size() == m.penetration_by_parts.size());
  CHECK(j["penetration_by_parts"][0]["parts"].size() == 2);
  CHECK(j["penetration_by_parts"][0]["share"].get<double>() ==
        Approx(m.penetration_by_parts[0].penetration / m.penetration));
  CHECK(std::string(penetration_part_name(kCanonCount)) == "static");
}

TEST_CASE("metrics: contact error is the mean height-normalised pair distance", "[metrics]") {
  Setup s(BodyShape{1.75f}, BodyShape{1.75f});
  const Character& c = s.src.character;
  Motion sm = make_motion(c.skeleton, 3, 30.0f, nullptr);
  // Hand-made contacts: frame 1 has two pairs, other frames none; identity correspondence.
  ContactAnalysis a;
  a.fps = 30;
  a.self.resize(3);
  SelfContact sc;
  sc.hand = ci(Canon::LeftHand);
  sc.other = ci(Canon::Hips);
  sc.pairs = {{10, 500, 0}, {20, 700, 0}};
  a.self[1].push_back(sc);
  a.feet.flags.assign(3, {1, 1, 1, 1});
  std::vector<uint32_t> identity(c.mesh.vertex_count());
  std::iota(identity.begin(), identity.end(), 0u);
  MetricsCase in = s.in(sm, sm);
  in.contacts = &a;
  in.correspondence = &identity;
  Metrics m = compute_metrics(in, fast());
  const auto& p = c.mesh.positions;
  const double h = s.rt.height;
  const double d1 = (p[10] - p[500]).norm() / h, d2 = (p[20] - p[700]).norm() / h;
  CHECK(m.contact_frames == 1);
  CHECK(m.contact_error == Approx((d1 + d2) / 2));
  CHECK(m.contact_error_squared == Approx((d1 * d1 + d2 * d2) / 2));
  CHECK(std::isnan(m.contact_error_per_frame[0]));
  CHECK(m.contact_error_per_frame[1] == Approx((d1 + d2) / 2));
  // Identity result with all-contact source feet standing still: accuracy 1.
  CHECK(m.foot_accuracy == 1.0);
}

TEST_CASE("metrics: foot accuracy 1 for the identity, 0.5 when the toes leave the ground",
          "[metrics]") {
  Setup s(BodyShape{1.75f}, BodyShape{1.75f});
  const Skeleton& sk = s.src.character.skeleton;
  // Standing 10 frames then sliding: source contacts vary over the clip.
  Motion sm = make_motion(sk, 20, 30.0f, [](int f, std::vector<Transform>& l) {
    if (f >= 10) l[ci(Canon::Hips)].translation.z() += 0.03f * (f - 9);
  });
  Metrics same = compute_metrics(s.in(sm, sm), fast());
  CHECK(same.foot_accuracy == 1.0);
  CHECK(same.position_error == Approx(0.0).margin(1e-9));
  // Standing source, result lifted 10 cm: heels agree, toes disagree.
  Motion stand = make_motion(sk, 10, 30.0f, nullptr);
  Motion lifted = make_motion(sk, 10, 30.0f, [](int, std::vector<Transform>& l) {
    l[ci(Canon::Hips)].translation.y() += 0.1f;
  });
  Metrics half = compute_metrics(s.in(stand, lifted), fast());
  CHECK(half.foot_accuracy == Approx(0.5));
  for (double a : half.foot_accuracy_per_frame)
    CHECK(a == Approx(0.5));
  // Per joint, and the flags behind it: the source stands on all four, the result on its heels.
  const auto j = metrics_to_json(half);
  CHECK(j["foot_accuracy_per_joint"]["left_heel"].get<double>() == Approx(1.0));
  CHECK(j["foot_accuracy_per_joint"]["left_toe"].get<double>() == Approx(0.0));
  CHECK(j["foot_accuracy_per_joint"]["right_heel"].get<double>() == Approx(1.0));
  CHECK(j["foot_accuracy_per_joint"]["right_toe"].get<double>() == Approx(0.0));
  CHECK(j["foot_contacts"]["joints"][1] == "left_toe");
  REQUIRE(j["foot_contacts"]["source"].size() == 10);
  REQUIRE(j["foot_contacts"]["result"].size() == 10);
  for (int f = 0; f < 10; ++f) {
    CHECK(j["foot_contacts"]["source"][f] == nlohmann::json({1, 1, 1, 1}));
    CHECK(j["foot_contacts"]["result"][f] == nlohmann::json({1, 0, 1, 0}));
  }
}

TEST_CASE("metrics: a result at another frame rate is resampled", "[metrics]") {
  Setup s(BodyShape{1.75f}, BodyShape{1.6f, 1.1f, 1.0f, 1.0f, 8, 12});
  Motion sm = wave(s.src.character.skeleton, 31);
  Motion result = copy_result(s, sm);
  Motion r60 = resample(result, 60.0f);
  Metrics m = compute_metrics(s.in(sm, r60), fast());
  CHECK(m.frames == 31);
  CHECK(m.position_error < 1e-6);
}

TEST_CASE("metrics: JSON keys and bad input", "[metrics]") {
  Setup s(BodyShape{1.75f}, BodyShape{1.75f});
  Motion sm = make_motion(s.src.character.skeleton, 5, 30.0f, nullptr);
  Metrics m = compute_metrics(s.in(sm, sm), fast());
  auto j = metrics_to_json(m);
  for (const char* k :
       {"penetration", "contact_error", "foot_accuracy", "position_error", "penetration_rate"}) {
    INFO(k);
    CHECK(j.contains(k));
    CHECK(j["per_frame"][k].size() == 5);
  }
  CHECK(j["contact_error"].is_null());
  CHECK(j["penetration"].get<double>() == 0.0);
  CHECK(j["penetration_by_parts"].empty()); // nothing collides

  Motion longer = make_motion(s.src.character.skeleton, 9, 30.0f, nullptr);
  CHECK_THROWS_WITH(compute_metrics(s.in(sm, longer), fast()),
                    Catch::Contains("not the same clip"));
  Character no_mesh = s.tgt.character;
  no_mesh.mesh = Mesh{};
  MetricsCase in = s.in(sm, sm);
  in.target = &no_mesh;
  CHECK_THROWS_WITH(compute_metrics(in, fast()), Catch::Contains("target needs a mesh"));
  MetricsCase missing;
  CHECK_THROWS_AS(compute_metrics(missing), Error);
}

TEST_CASE("penetration rate: zero at rest, counts limb vertices behind the body", "[metrics]") {
  CylinderBody b = make_cylinder_body(BodyShape{});
  CanonRig rig = build_canon_rig(b.character, b.map);
  PenetrationRate rate(b.character, rig);
  CHECK(rate.counted_limb_vertices() > 0);
  const Mesh& mesh = b.character.mesh;
  CHECK(rate.rate(mesh.positions, mesh.normals) == 0.0);
  // Move the whole left forearm into the chest centre: those vertices are inside.
  auto pos = mesh.positions;
  int moved = 0;
  for (size_t v = 0; v < pos.size(); ++v)
    if (b.params[v].part >= 0 && b.parts[b.params[v].part].joint == ci(Canon::LeftForeArm)) {
      pos[v] =
          rig.rest_pos[ci(Canon::Spine1)] + 0.2f * (pos[v] - rig.rest_pos[ci(Canon::LeftForeArm)]);
      ++moved;
    }
  REQUIRE(moved > 0);
  double r = rate.rate(pos, mesh.normals);
  CHECK(r > 0.0);
  CHECK(r <= double(moved) / rate.counted_limb_vertices() + 1e-9);
}

TEST_CASE("penetration pairs: bone hops and owners on the test body", "[metrics]") {
  CylinderBody b = make_cylinder_body(BodyShape{});
  const CanonRig rig = build_canon_rig(b.character, b.map);
  const auto h = canonical_bone_hops(rig);
  CHECK(h[ci(Canon::LeftArm)][ci(Canon::LeftArm)] == 0);
  CHECK(h[ci(Canon::LeftArm)][ci(Canon::LeftForeArm)] == 1);
  CHECK(h[ci(Canon::LeftArm)][ci(Canon::Spine2)] == 2); // via the shoulder
  CHECK(h[ci(Canon::LeftUpLeg)][ci(Canon::RightUpLeg)] == 2);
  CHECK(h[ci(Canon::LeftHand)][ci(Canon::RightHand)] == 8);
  CHECK(h[ci(Canon::Head)][ci(Canon::Hips)] == 5);
  const auto owner = dominant_triangle_owners(rig, b.character.mesh.triangles);
  // Every cylinder's triangles belong to the cylinder's joint (its main weight is >= 0.6).
  for (size_t t = 0; t < owner.size(); ++t)
    CHECK(owner[t] == b.parts[size_t(b.params[b.character.mesh.triangles[t][0]].part)].joint);
  // Without the spine joints the hops contract: LeftArm to Hips is then 2 (shoulder, hips).
  CanonRig sparse = rig;
  sparse.present[ci(Canon::Spine)] = sparse.present[ci(Canon::Spine1)] =
      sparse.present[ci(Canon::Spine2)] = false;
  CHECK(canonical_bone_hops(sparse)[ci(Canon::LeftArm)][ci(Canon::Hips)] == 2);
  CHECK(canonical_bone_hops(sparse)[ci(Canon::Spine1)][ci(Canon::Hips)] == 0);
  CHECK_THROWS_AS(
      motion_penetration_rule(rig, b.character.mesh.positions, b.character.mesh.triangles, -2),
      Error);
}

// KayKit Barbarian is made of separate overlapping pieces (arms and legs sunk into the body,
// the hat into the head): in its bind pose thousands of triangle pairs intersect. A motion that
// adds nothing must measure 0; an arm swung through the body must not.
TEST_CASE("metrics: overlapping pieces of a shared character are not penetration", "[metrics]") {
  REQUIRE_SHARED_DATA();
  const Character c =
      load_asset(data_path("characters/kaykit_adventurers/Barbarian.glb")).character;
  const Motion rest = Motion::rest_pose(c.skeleton, 6, 30.0f);
  MetricsSettings on = fast();
  Metrics m = compute_metrics(c, rest, c, rest, on);
  CHECK(m.penetration == 0.0);
  CHECK(m.penetration_rate == 0.0);
  // The old measure (every pair, bind-pose intersections included) is far from 0.
  MetricsSettings off = fast();
  off.ignore_rest_intersections = false;
  off.skip_adjacent_hops = -1;
  Metrics all = compute_metrics(c, rest, c, rest, off);
  INFO("bind pose, every pair: penetration " << all.penetration << ", rate "
                                             << all.penetration_rate);
  CHECK(all.penetration > 1.0);

  // The left upper arm turned 180 degrees about +Y (in world space) from frame 3: the arm
  // points through the chest.
  const HumanoidMap map = map_humanoid(c.skeleton);
  const int arm = map[Canon::LeftArm];
  REQUIRE(arm >= 0);
  const auto world = c.skeleton.rest_world();
  const int parent = c.skeleton.parents[size_t(arm)];
  const Quat pw(world[size_t(parent)].block<3, 3>(0, 0).normalized());
  Motion swung = rest;
  const Quat turn(Eigen::AngleAxisf(float(M_PI), Vec3::UnitY()));
  for (int f = 3; f < swung.frames; ++f)
    swung.rotation(f, arm) =
        (pw.inverse() * turn * pw * c.skeleton.rest[size_t(arm)].rotation).normalized();
  Metrics sw = compute_metrics(c, rest, c, swung, on);
  INFO("arm through the body: penetration per frame " << sw.penetration_per_frame[0] << " "
                                                      << sw.penetration_per_frame[5] << ", rate "
                                                      << sw.penetration_rate_per_frame[5]);
  CHECK(sw.penetration_per_frame[0] == 0.0);
  CHECK(sw.penetration_per_frame[5] > 0.0);
  CHECK(sw.penetration_rate_per_frame[0] == 0.0);
  CHECK(sw.penetration_rate_per_frame[5] > 0.0);
}
