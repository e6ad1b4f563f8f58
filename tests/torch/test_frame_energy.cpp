// The fused one-frame energy (retarget/torch/frame_energy.h) against the op-based terms of
// energy_torch.h: value, each term and the gradients, on a penetrating pose with a contact pair
// and flagged feet, with every weight on, some off, and a rig with missing joints.
#include "engine/core/error.h"
#include "engine/geometry/collision.h"
#include "retarget/canon/canon_rig.h"
#include "retarget/torch/active_set.h"
#include "retarget/torch/frame_energy.h"
#include "tests/support.h"
#include "tests/torch/synthetic.h"

#include <random>

using namespace tactile;
namespace en = tactile::energy;
using torch::Tensor;

namespace {

float max_abs(const Tensor& t) {
  return t.abs().max().item<float>();
}

struct Scene {
  Character c = test::synthetic_character();
  CanonRig rig;
  en::TorchRig tr;
  en::FrameConstants k;
  en::ActiveSet active;
  Tensor warm_rot, prev_hips, prev_pos, ob;

  explicit Scene(const HumanoidMap& map) {
    rig = build_canon_rig(c, map);
    tr = en::TorchRig::build(rig);
    // Left forearm bent into the torso (penetration), a contact pair between the hands, both
    // feet flagged, nonzero source velocities.
    CanonPose warm = test::synthetic_gradient_pose(rig);
    CanonPose prev;
    prev.hips = rig.rest_pos[ci(Canon::Hips)];
    FrameInputs in;
    in.source.reference.local[ci(Canon::Spine1)] = Quat(Eigen::AngleAxisf(0.2f, Vec3::UnitX()));
    in.source.reference.hips = rig.rest_pos[ci(Canon::Hips)] + Vec3(0.02f, -0.01f, 0.01f);
    in.source.root_velocity = Vec3(0.01f, 0, 0.02f);
    for (auto& e : in.source.ee_velocity)
      e = Vec3(0.004f, -0.002f, 0.003f);
    in.foot_contact = {true, true, true, false};
    in.foot_velocity_scale = foot_velocity_scale(60); // 4: the 60 fps factor
    // Left heel and right heel planted a few cm away (FootAnchors); the right toe's anchor is
    // ignored (no contact), the left toe compares with the previous frame.
    in.foot_anchored = {true, false, true, true};
    for (int f = 0; f < 4; ++f)
      in.foot_anchor[f] = rig.rest_pos[ci(kFootCanonJoints[f])] + Vec3(0.03f, 0.01f, -0.02f * f);
    k = en::FrameConstants::build({&in});

    warm_rot = en::pose_rotations({warm});
    prev_hips = en::pose_hips({prev});
    prev_pos = en::canon_fk(tr, en::pose_rotations({prev}), prev_hips).pos.contiguous();
    ob = en::pose_hips({warm}) - prev_hips;

    en::CanonFk f0 = en::canon_fk(tr, warm_rot, en::pose_hips({warm}));
    Tensor all0 = en::canon_skin(f0, en::skin_rows_all(tr)).contiguous();
    CollisionDetector det(c.mesh);
    det.update(all0.data_ptr<float>());
    std::vector<TrianglePair> found = det.intersecting();
    REQUIRE(!found.empty());
    std::vector<float> weights(found.size());
    for (size_t i = 0; i < found.size(); ++i)
      weights[i] = 0.5f + float(i % 3) * 0.25f;
    uint32_t lh = test::box_vertex(test::side_box(0, test::kBoxHand), 6);
    uint32_t rh = test::box_vertex(test::side_box(1, test::kBoxHand), 6);
    uint32_t lh2 = test::box_vertex(test::side_box(0, test::kBoxHand), 2);
    en::ActiveSetBuilder b(c.mesh.vertex_count(), c.mesh.triangles);
    active = b.build(tr, {{lh, rh}, {lh2, rh}}, found, weights, 0.5);
    REQUIRE(active.has_contacts);
    REQUIRE(active.has_pen);
  }

  en::Terms op_terms(const Tensor& local, const Tensor& o, const EnergyWeights& w) const {
    en::CanonFk fk = en::canon_fk(tr, local, prev_hips + o);
    en::Terms t;
    active.add_terms(tr, fk, t);
    if (w.gamma > 0) t.foot = en::e_foot(tr, fk.pos, prev_pos, k);
    if (w.rho > 0)
      t.weak_rotation = en::e_weak_rotation(tr, local, k.reference_rot, w.torso_weight);
    t.weak_root = en::e_weak_root(o, en::weak_root_target(k, prev_hips, w.root_pull));
    if (w.omega > 0) t.ee = en::e_ee(tr, fk.pos, prev_pos, k.ee_velocity);
    return t;
  }

  en::FrameEnergyInputs fused_inputs(const EnergyWeights& w) const {
    return {tr, &active, k, w, true, prev_hips, prev_pos};
  }
};

double value(const Tensor& t) {
  return t.defined() ? t.sum().item<double>() : 0.0;
}

} // namespace

TEST_CASE("fused frame energy equals the op-based E_full, terms and gradients", "[torch]") {
  HumanoidMap partial = test::synthetic_map();
  partial.joint[ci(Canon::Spine2)] = -1;
  partial.joint[ci(Canon::LeftToeBase)] = -1;
  EnergyWeights all;
  all.lambda = 1000, all.beta = 2, all.gamma = 100, all.rho = 10, all.omega = 3;
  all.root_pull = 0.5, all.torso_weight = 3;
  EnergyWeights some = all;
  some.lambda = 0, some.omega = 0, some.rho = 0, some.root_weight = 7;
  EnergyWeights no_int = all;
  no_int.beta = 0, no_int.gamma = 0, no_int.root_pull = 1;
  std::mt19937 g(5);
  std::normal_distribution<float> nd(0, 0.05f);
  int checked = 0;
  for (const HumanoidMap& map : {test::synthetic_map(), partial}) {
    Scene s(map);
    for (const EnergyWeights& w : {all, some, no_int}) {
      Tensor aa = torch::zeros({1, kCanonCount, 3});
      for (int j = 0; j < kCanonCount; ++j)
        for (int i = 0; i < 3; ++i)
          aa[0][j][i] = nd(g);
      Tensor grads[2][2];
      double totals[2];
      en::Terms op;
      en::FrameEnergyTerms fused;
      for (int v = 0; v < 2; ++v) {
        Tensor a = aa.clone().requires_grad_(true), o = s.ob.clone().requires_grad_(true);
        Tensor local = torch::matmul(s.warm_rot, en::axis_angle_to_matrix(a));
        Tensor e;
        if (v == 0) {
          op = s.op_terms(local, o, w);
          e = en::e_full(op, w).sum();
        } else {
          en::FrameEnergyInputs in = s.fused_inputs(w);
          e = en::fused_frame_energy(in, local, o, &fused).sum();
        }
        totals[v] = e.item<double>();
        e.backward();
        grads[v][0] = a.grad();
        grads[v][1] = o.grad();
      }
      INFO("weights lambda " << w.lambda << " beta " << w.beta << " rho " << w.rho);
      CHECK(totals[1] == Approx(totals[0]).epsilon(1e-5));
      CHECK(fused.total == Approx(totals[0]).epsilon(1e-5));
      if (w.lambda > 0) CHECK(fused.j2j == Approx(value(op.j2j)).epsilon(1e-5));
      if (w.beta > 0) {
        CHECK(fused.penetration > 0);
        CHECK(fused.penetration == Approx(value(op.penetration)).epsilon(1e-5));
      }
      if (w.gamma > 0) CHECK(fused.foot == Approx(value(op.foot)).epsilon(1e-5));
      if (w.rho > 0) CHECK(fused.weak_rotation == Approx(value(op.weak_rotation)).epsilon(1e-5));
      CHECK(fused.weak_root == Approx(value(op.weak_root)).epsilon(1e-5).margin(1e-12));
      if (w.omega > 0) CHECK(fused.ee == Approx(value(op.ee)).epsilon(1e-5));
      const float scale0 = std::max(1e-3f, max_abs(grads[0][0]));
      const float scale1 = std::max(1e-3f, max_abs(grads[0][1]));
      CHECK(max_abs(grads[1][0] - grads[0][0]) < 1e-4f * scale0);
      CHECK(max_abs(grads[1][1] - grads[0][1]) < 1e-4f * scale1);
      ++checked;
    }
  }
  CHECK(checked == 6);
}

TEST_CASE("fused frame energy without grad mode and with bad inputs", "[torch]") {
  Scene s(test::synthetic_map());
  EnergyWeights w;
  en::FrameEnergyInputs in = s.fused_inputs(w);
  {
    torch::NoGradGuard ng;
    Tensor e = en::fused_frame_energy(in, s.warm_rot, s.ob);
    CHECK(
        e.item<double>() ==
        Approx(en::e_full(s.op_terms(s.warm_rot, s.ob, w), w).sum().item<double>()).epsilon(1e-5));
  }
  CHECK_THROWS_AS(en::fused_frame_energy(in, torch::zeros({1, 21, 3, 3}), s.ob), Error);
  CHECK_THROWS_AS(en::fused_frame_energy(in, s.warm_rot, torch::zeros({1, 2})), Error);
  en::FrameEnergyInputs bad = in;
  bad.prev_pos = s.prev_pos.transpose(1, 2);
  CHECK_THROWS_AS(en::fused_frame_energy(bad, s.warm_rot, s.ob), Error);
  bad = in;
  bad.rig = nullptr;
  CHECK_THROWS_AS(en::fused_frame_energy(bad, s.warm_rot, s.ob), Error);
}

TEST_CASE("E_foot's velocity part is priced per 1/30 s at any frame rate", "[torch]") {
  CHECK(foot_velocity_scale(30) == 1.0f);
  CHECK(foot_velocity_scale(120) == 16.0f);
  CHECK(foot_velocity_scale(60) == 4.0f);
  CHECK(foot_velocity_scale(24) == 1.0f);
  CHECK(foot_velocity_scale(0) == 1.0f);
  // The scene's flagged feet, their velocity factor set to 0 (height only), 1 and 16: both
  // implementations scale the velocity part and only it.
  Scene s(test::synthetic_map());
  EnergyWeights w;
  Tensor local = s.warm_rot;
  double op[3], fused[3];
  const float scales[3] = {0.0f, 1.0f, 16.0f};
  for (int i = 0; i < 3; ++i) {
    s.k.foot_velocity_scale = torch::full({1}, scales[i]);
    op[i] = value(s.op_terms(local, s.ob, w).foot);
    en::FrameEnergyTerms t;
    en::fused_frame_energy(s.fused_inputs(w), local, s.ob, &t);
    fused[i] = t.foot;
  }
  REQUIRE(op[1] > op[0]);
  CHECK(op[2] - op[0] == Approx(16 * (op[1] - op[0])).epsilon(1e-4));
  for (int i = 0; i < 3; ++i)
    CHECK(fused[i] == Approx(op[i]).epsilon(1e-5));
}
