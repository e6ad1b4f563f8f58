// The LibTorch energy (retarget/torch/energy_torch.h): canonical FK/skinning against the Eigen
// reference, each term against a hand-computed value, autograd against finite differences,
// and batching.
#include "engine/core/error.h"
#include "engine/geometry/collision.h"
#include "retarget/canon/canon_rig.h"
#include "retarget/torch/energy_torch.h"
#include "retarget/torch/frame_inputs.h"
#include "tests/support.h"
#include "tests/torch/synthetic.h"

#include <cmath>
#include <random>

using namespace tactile;
namespace en = tactile::energy;
using torch::Tensor;

namespace {

Quat random_quat(std::mt19937& g, float max_angle) {
  std::uniform_real_distribution<float> u(-1, 1);
  Vec3 axis(u(g), u(g), u(g));
  if (axis.norm() < 1e-3f) axis = Vec3::UnitX();
  return Quat(Eigen::AngleAxisf(max_angle * u(g), axis.normalized()));
}

CanonPose random_pose(std::mt19937& g, float max_angle) {
  CanonPose p;
  for (auto& q : p.local)
    q = random_quat(g, max_angle);
  std::uniform_real_distribution<float> u(-0.3f, 0.3f);
  p.hips = Vec3(u(g), 1 + u(g), u(g));
  return p;
}

float max_abs(const Tensor& t) {
  return t.abs().max().item<float>();
}

} // namespace

TEST_CASE("torch canonical FK and skinning equal canon_fk and canon_skin", "[torch]") {
  Character c = test::synthetic_character();
  HumanoidMap full = test::synthetic_map();
  HumanoidMap partial = full;                  // missing canonical joints: they follow the owner
  partial.joint[ci(Canon::Neck)] = -1;         // (the neck joint follows Spine2)
  partial.joint[ci(Canon::LeftShoulder)] = -1; // (the clavicle follows Spine2)
  partial.joint[ci(Canon::RightToeBase)] = -1; // (the toe follows the foot)
  std::mt19937 g(7);
  for (const HumanoidMap* map : {&full, &partial}) {
    CanonRig rig = build_canon_rig(c, *map);
    en::TorchRig tr = en::TorchRig::build(rig);
    REQUIRE(tr.vertex_count() == c.mesh.vertex_count());
    std::vector<CanonPose> poses;
    for (int n = 0; n < 4; ++n)
      poses.push_back(random_pose(g, 2.5f));
    en::CanonFk fk = en::canon_fk(tr, en::pose_rotations(poses), en::pose_hips(poses));
    Tensor verts = en::canon_skin(fk, en::skin_rows_all(tr));
    for (int n = 0; n < 4; ++n) {
      CanonWorld w = canon_fk(rig, poses[n]);
      std::vector<Vec3> ref;
      canon_skin(rig, w, ref);
      float dp = 0, dr = 0, dv = 0;
      for (int k = 0; k < kCanonCount; ++k) {
        Mat3 R = w.rot[k].toRotationMatrix();
        for (int i = 0; i < 3; ++i) {
          dp = std::max(dp, std::abs(fk.pos[n][k][i].item<float>() - w.pos[k][i]));
          for (int j = 0; j < 3; ++j)
            dr = std::max(dr, std::abs(fk.rot[n][k][i][j].item<float>() - R(i, j)));
        }
      }
      Tensor vn = verts[n].contiguous();
      auto va = vn.accessor<float, 2>();
      for (size_t v = 0; v < ref.size(); ++v)
        for (int i = 0; i < 3; ++i)
          dv = std::max(dv, std::abs(va[v][i] - ref[v][i]));
      CHECK(dp < 1e-5f);
      CHECK(dr < 1e-5f);
      CHECK(dv < 1e-5f);
    }
    // A subset of rows skins those vertices only.
    Tensor idx = torch::tensor({5, 77, 3}, torch::kInt64);
    Tensor sub = en::canon_skin(fk, en::skin_rows(tr, idx));
    CHECK(max_abs(sub - verts.index_select(1, idx)) < 1e-6f);
  }
}

TEST_CASE("rotation helpers", "[torch]") {
  std::mt19937 g(3);
  for (int i = 0; i < 5; ++i) {
    Quat q = random_quat(g, 3.0f);
    Tensor t = torch::tensor({q.x(), q.y(), q.z(), q.w()});
    Tensor R = en::quat_to_matrix(t);
    Mat3 ref = q.toRotationMatrix();
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        CHECK(R[a][b].item<float>() == Approx(ref(a, b)).margin(1e-6));
    // axis-angle: exp of the rotation vector equals the quaternion's matrix.
    Eigen::AngleAxisf aa(q);
    Vec3 rv = aa.axis() * aa.angle();
    Tensor E = en::axis_angle_to_matrix(torch::tensor({rv.x(), rv.y(), rv.z()}));
    CHECK(max_abs(E - R) < 1e-5f);
    // 6D: the first two columns give back the matrix.
    Tensor d6 = torch::cat({R.select(1, 0), R.select(1, 1)});
    CHECK(max_abs(en::matrix_from_6d(d6) - R) < 1e-5f);
  }
  Tensor I = en::axis_angle_to_matrix(torch::zeros({3}));
  CHECK(max_abs(I - torch::eye(3)) == 0.0f);
  // Round trip through a CanonPose.
  CanonPose p = random_pose(g, 2.0f);
  CanonPose back = en::pose_from_tensors(en::pose_rotations({p})[0], en::pose_hips({p})[0]);
  for (int k = 0; k < kCanonCount; ++k)
    CHECK(std::abs(back.local[k].dot(p.local[k])) == Approx(1.0f).margin(1e-5));
  CHECK((back.hips - p.hips).norm() < 1e-6f);
}

TEST_CASE("each energy term matches a hand-computed value", "[torch]") {
  Character c = test::synthetic_character();
  CanonRig rig = build_canon_rig(c, test::synthetic_map());
  en::TorchRig tr = en::TorchRig::build(rig);
  const float h = rig.height;
  REQUIRE(h > 1.5f);

  SECTION("E_j2j: mean squared distance of the pairs") {
    Tensor v = torch::tensor({0.f, 0.f, 0.f, 3.f, 4.f, 0.f, 1.f, 1.f, 1.f}).view({1, 3, 3});
    auto pairs = en::ContactPairs::build({{{0, 1}, {0, 2}}}, 3);
    CHECK(en::e_j2j(v, pairs).item<float>() == Approx((25.0 + 3.0) / 2));
    auto none = en::ContactPairs::build({{}}, 3);
    CHECK(en::e_j2j(v, none).item<float>() == 0.0f);
    // Batched: frame 1 has one pair, frame 0 none.
    Tensor v2 = torch::cat({v, v * 2});
    auto mixed = en::ContactPairs::build({{}, {{1, 2}}}, 3);
    Tensor e = en::e_j2j(v2, mixed);
    CHECK(e[0].item<float>() == 0.0f);
    CHECK(e[1].item<float>() == Approx(4.0 * (4 + 9 + 1)));
  }

  SECTION("E_int: a vertex on the receiver's cone axis at depth 0.1") {
    // Receiver: equilateral, circumcentre 0, circumradius 1, normal +z. Intruder: a sliver in
    // the x = 0 plane (normal +x) whose tip is 0.1 behind the receiver's centre and whose other
    // vertices sit at h = sigma (psi = 0). With sigma = 0.5 the tip has Phi = 0 and
    // Upsilon(-0.1) = 0.1 / (2 sigma) + (3 - 2 sigma) / 4 = 0.6, psi = 0.36, psi^2 = 0.1296.
    // The receiver's vertices lie outside the intruder's cone (h >= sigma or Phi > 1).
    float s3 = std::sqrt(3.0f) / 2;
    Tensor v = torch::tensor({1.f, 0.f, 0.f, -0.5f, s3, 0.f, -0.5f, -s3, 0.f, //
                              0.f, 0.f, -0.1f, 0.f, 0.05f, 0.5f, 0.f, -0.05f, 0.5f})
                   .view({1, 6, 3});
    en::PenetrationPairs p;
    p.triangles = {{0, 1, 2}, {3, 4, 5}};
    p.pairs = {{0, 1}};
    p.weights = {{0.5f}};
    p.sigma = 0.5;
    CHECK(en::e_int_raw(v, p).item<float>() == Approx(0.5 * 0.1296).epsilon(1e-4));
    // The energy's E_int works on height-normalised positions: the same configuration scaled
    // by the height gives the same value.
    en::TorchRig scaled;
    scaled.height = 1.7f;
    CHECK(en::e_int(scaled, v * 1.7f, p).item<float>() == Approx(0.5 * 0.1296).epsilon(1e-4));
    // Backward gives the analytic gradient; the tip is pushed out along +z (towards h >= 0).
    Tensor vg = v.clone().requires_grad_(true);
    en::e_int_raw(vg, p).sum().backward();
    CHECK(vg.grad()[0][3][2].item<float>() < 0);
  }

  SECTION("E_foot: velocity and height over the ground of the flagged joints") {
    CanonPose rest; // identity rotations at the rest hips: feet exactly on their rest height
    rest.hips = rig.rest_pos[ci(Canon::Hips)];
    CanonPose up = rest;
    up.hips += Vec3(0, 0.1f, 0.2f);
    en::CanonFk a = en::canon_fk(tr, en::pose_rotations({rest}), en::pose_hips({rest}));
    en::CanonFk b = en::canon_fk(tr, en::pose_rotations({up}), en::pose_hips({up}));
    Tensor flags = torch::tensor({1.f, 0.f, 0.f, 1.f}).view({1, 4});
    // Two joints, each |v|^2 = 0.05 and y^2 = 0.01.
    CHECK(en::e_foot(tr, b.pos, a.pos, flags).item<float>() == Approx(2 * 0.06 / h).epsilon(1e-4));
    CHECK(en::e_foot(tr, a.pos, a.pos, flags).item<float>() == Approx(0).margin(1e-10));
    CHECK(en::e_foot(tr, b.pos, a.pos, torch::zeros({1, 4})).item<float>() == 0.0f);
  }

  SECTION("E_foot with anchors: a planted joint's displacement from where it was planted") {
    CanonPose rest;
    rest.hips = rig.rest_pos[ci(Canon::Hips)];
    CanonPose up = rest;
    up.hips += Vec3(0, 0.1f, 0.2f);
    en::CanonFk b = en::canon_fk(tr, en::pose_rotations({up}), en::pose_hips({up}));
    FrameInputs in;
    in.foot_contact = {true, false, false, true};
    in.foot_anchored = {true, true, false, false}; // the left toe's anchor: no contact, unused
    in.foot_anchor[0] = rig.rest_pos[ci(Canon::LeftFoot)];
    in.foot_anchor[1] = Vec3(5, 5, 5);
    const en::FrameConstants k = en::FrameConstants::build({&in});
    // Left heel: |v|^2 = 0.05 from its anchor, y^2 = 0.01; right toe: no motion from t-1 (the
    // previous frame is the pose itself), y^2 = 0.01.
    CHECK(en::e_foot(tr, b.pos, b.pos, k).item<float>() == Approx((0.06 + 0.01) / h).epsilon(1e-4));
    CHECK(en::e_foot(tr, b.pos, b.pos, k.foot_flags).item<float>() ==
          Approx(2 * 0.01 / h).epsilon(1e-4));
  }

  SECTION("FootAnchors: planted at the first contact frame, moved with the source's foot") {
    // The source's foot (SourceFrame::foot_position) stands still, then rolls 3 cm forward;
    // the output planted its foot elsewhere and then crept further.
    CanonPose p0, p1, p2;
    p0.hips = rig.rest_pos[ci(Canon::Hips)] + Vec3(0.01f, 0, 0.02f);
    p1 = p0;
    p1.hips += Vec3(0.01f, 0, 0.02f);
    p2 = p1;
    p2.hips += Vec3(0.03f, 0, 0.01f);
    auto foot = [&](const CanonPose& p) { return canon_fk(rig, p).pos[ci(Canon::LeftFoot)]; };
    const Vec3 still(0.1f, 0.05f, 0.3f);
    FootAnchors anchors;
    FrameInputs f0, f1, f2, off, released, again;
    for (FrameInputs* f : {&f0, &f1, &f2, &off, &again}) {
      f->foot_contact = {true, false, false, false};
      f->source.foot_position.fill(still);
    }
    f2.source.foot_position[0] = still + Vec3(0, 0, 0.03f);
    anchors.apply(f0);
    CHECK_FALSE(f0.foot_anchored[0]); // no output frame before: nothing planted yet
    anchors.update(rig, f0, p0);
    anchors.apply(f1);
    REQUIRE(f1.foot_anchored[0]);
    CHECK_FALSE(f1.foot_anchored[1]);
    CHECK((f1.foot_anchor[0] - foot(p0)).norm() < 1e-6f); // where frame 0 planted it
    anchors.update(rig, f1, p1); // held: not moved to where frame 1 put the foot
    anchors.apply(f2);
    CHECK((f2.foot_anchor[0] - (foot(p0) + Vec3(0, 0, 0.03f))).norm() < 1e-5f); // the roll
    anchors.apply(off, false);
    CHECK_FALSE(off.foot_anchored[0]); // EnergyWeights::foot_anchor off
    anchors.update(rig, released, p2); // contact over
    anchors.apply(again);
    CHECK_FALSE(again.foot_anchored[0]);
    anchors.update(rig, again, p2); // a new contact plants the foot where it is now
    anchors.apply(f1);
    CHECK((f1.foot_anchor[0] - foot(p2)).norm() < 1e-5f);
  }

  SECTION("E_weak: Frobenius rotation distance and root velocity") {
    CanonPose a, b;
    const float angle = 0.7f;
    b.local[ci(Canon::LeftShoulder)] = Quat(Eigen::AngleAxisf(angle, Vec3(1, 2, 3).normalized()));
    Tensor d = en::e_weak_rotation(tr, en::pose_rotations({b}), en::pose_rotations({a}));
    CHECK(d.item<float>() == Approx(8 * std::pow(std::sin(angle / 2), 2)).epsilon(1e-4));
    // A joint the rig lacks does not count.
    HumanoidMap m = test::synthetic_map();
    m.joint[ci(Canon::LeftShoulder)] = -1;
    en::TorchRig tr2 = en::TorchRig::build(build_canon_rig(c, m));
    CHECK(
        en::e_weak_rotation(tr2, en::pose_rotations({b}), en::pose_rotations({a})).item<float>() ==
        0.0f);
    // The torso weight scales the spine, neck and head, not the shoulders and limbs.
    const float one = 8 * std::pow(std::sin(angle / 2), 2);
    CHECK(en::e_weak_rotation(tr, en::pose_rotations({b}), en::pose_rotations({a}), 10.0)
              .item<float>() == Approx(one).epsilon(1e-4));
    CanonPose limb;
    limb.local[ci(Canon::LeftForeArm)] = b.local[ci(Canon::LeftShoulder)];
    CHECK(en::e_weak_rotation(tr, en::pose_rotations({limb}), en::pose_rotations({a}), 10.0)
              .item<float>() == Approx(one).epsilon(1e-4));
    CanonPose spine = limb;
    spine.local[ci(Canon::Spine1)] = b.local[ci(Canon::LeftShoulder)];
    CHECK(en::e_weak_rotation(tr2, en::pose_rotations({spine}), en::pose_rotations({a}), 3.0)
              .item<float>() == Approx(4 * one).epsilon(1e-4)); // a rig without a shoulder
    CHECK(en::e_weak_rotation(tr, en::pose_rotations({spine}), en::pose_rotations({a}), 3.0)
              .item<float>() == Approx(4 * one).epsilon(1e-4));
    Tensor r = en::e_weak_root(torch::tensor({{1.f, 2.f, 3.f}}), torch::tensor({{0.f, 2.f, 1.f}}));
    CHECK(r.item<float>() == Approx(5.0));
  }

  SECTION("E_ee: end-effector velocities over the heights") {
    CanonPose a;
    a.hips = rig.rest_pos[ci(Canon::Hips)];
    CanonPose b = a;
    b.hips += Vec3(0.03f, 0, -0.04f); // every end effector moves by (0.03, 0, -0.04)
    en::CanonFk fa = en::canon_fk(tr, en::pose_rotations({a}), en::pose_hips({a}));
    en::CanonFk fb = en::canon_fk(tr, en::pose_rotations({b}), en::pose_hips({b}));
    Tensor src = torch::zeros({1, 4, 3});
    CHECK(en::e_ee(tr, fb.pos, fa.pos, src).item<float>() ==
          Approx(4 * 0.0025 / (h * h)).epsilon(1e-4));
    src.select(1, 0).select(1, 0).fill_(0.03f / h); // left hand's x matches
    CHECK(en::e_ee(tr, fb.pos, fa.pos, src).item<float>() ==
          Approx((4 * 0.0025 - 0.0009) / (h * h)).epsilon(1e-4));
  }

  SECTION("E_full weights each term") {
    en::Terms t;
    t.j2j = torch::tensor({1.f});
    t.penetration = torch::tensor({2.f});
    t.foot = torch::tensor({3.f});
    t.weak_rotation = torch::tensor({4.f});
    t.weak_root = torch::tensor({5.f});
    t.ee = torch::tensor({6.f});
    EnergyWeights w;
    w.lambda = 10, w.beta = 100, w.gamma = 1000, w.rho = 0.1, w.omega = 0.01, w.root_weight = 2;
    CHECK(en::e_full(t, w).item<float>() == Approx(10 + 200 + 3000 + 0.4 + 10 + 0.06));
  }
}

TEST_CASE("autograd gradient of E_full through FK and skinning matches finite differences",
          "[torch]") {
  Character c = test::synthetic_character();
  CanonRig rig = build_canon_rig(c, test::synthetic_map());
  en::TorchRig tr = en::TorchRig::build(rig);
  // A pose with the left forearm bent into the torso (penetration), a contact pair between the
  // hands, both feet flagged, and nonzero source velocities.
  CanonPose warm = test::synthetic_gradient_pose(rig);
  CanonPose prev;
  prev.hips = rig.rest_pos[ci(Canon::Hips)];
  CanonPose ref;
  ref.local[ci(Canon::Spine1)] = Quat(Eigen::AngleAxisf(0.2f, Vec3::UnitX()));

  en::CanonFk f0 = en::canon_fk(tr, en::pose_rotations({warm}), en::pose_hips({warm}));
  Tensor all0 = en::canon_skin(f0, en::skin_rows_all(tr)).contiguous();
  CollisionDetector det(c.mesh);
  det.update(all0.data_ptr<float>());
  auto found = det.intersecting();
  REQUIRE(!found.empty());
  en::PenetrationPairs pen;
  pen.triangles = c.mesh.triangles;
  pen.pairs.resize(1);
  pen.weights.resize(1);
  for (auto& p : found) {
    pen.pairs[0].push_back(p.first);
    pen.pairs[0].push_back(p.second);
    pen.weights[0].push_back(1.0f);
  }
  pen.sigma = 0.5;
  uint32_t lh = test::box_vertex(test::side_box(0, test::kBoxHand), 6);
  uint32_t rh = test::box_vertex(test::side_box(1, test::kBoxHand), 6);
  auto contacts = en::ContactPairs::build({{{lh, rh}}}, c.mesh.vertex_count());
  Tensor warm_rot = en::pose_rotations({warm});
  Tensor prev_hips = en::pose_hips({prev});
  Tensor prev_pos = en::canon_fk(tr, en::pose_rotations({prev}), prev_hips).pos;
  Tensor ref_rot = en::pose_rotations({ref});
  Tensor src_root = torch::tensor({{0.01f, 0.0f, 0.02f}});
  Tensor src_ee = torch::full({1, 4, 3}, 0.004f);
  Tensor flags = torch::ones({1, 4});
  EnergyWeights w;
  w.lambda = 2, w.beta = 1, w.gamma = 3, w.rho = 0.5, w.omega = 5;

  auto energy = [&](const Tensor& aa, const Tensor& ob, en::Terms* out = nullptr) {
    Tensor local = torch::matmul(warm_rot, en::axis_angle_to_matrix(aa));
    Tensor hips = prev_hips + ob;
    en::CanonFk fk = en::canon_fk(tr, local, hips);
    Tensor verts = en::canon_skin(fk, en::skin_rows_all(tr));
    en::Terms t;
    t.j2j = en::e_j2j(verts, contacts);
    t.penetration = en::e_int(tr, verts, pen);
    t.foot = en::e_foot(tr, fk.pos, prev_pos, flags);
    t.weak_rotation = en::e_weak_rotation(tr, local, ref_rot);
    t.weak_root = en::e_weak_root(ob, src_root);
    t.ee = en::e_ee(tr, fk.pos, prev_pos, src_ee);
    if (out) *out = t;
    return en::e_full(t, w).sum();
  };
  std::mt19937 g(11);
  std::normal_distribution<float> nd(0, 0.05f);
  Tensor aa = torch::zeros({1, kCanonCount, 3});
  for (int k = 0; k < kCanonCount; ++k)
    for (int j = 0; j < 3; ++j)
      aa[0][k][j] = nd(g);
  Tensor ob = (en::pose_hips({warm}) - prev_hips);
  Tensor aag = aa.clone().requires_grad_(true), obg = ob.clone().requires_grad_(true);
  en::Terms terms;
  energy(aag, obg, &terms).backward();
  REQUIRE(terms.penetration.item<float>() > 0);
  REQUIRE(terms.j2j.item<float>() > 0);

  // Central differences (float32: step 1e-3) on every coordinate of the parameters.
  const float eps = 1e-3f;
  double err2 = 0, norm2 = 0;
  auto check = [&](Tensor& x, const Tensor& grad) {
    auto flat = x.view({-1});
    auto gflat = grad.view({-1});
    for (int64_t i = 0; i < flat.size(0); ++i) {
      float x0 = flat[i].item<float>();
      flat[i] = x0 + eps;
      double ep = energy(aa, ob).item<double>();
      flat[i] = x0 - eps;
      double em = energy(aa, ob).item<double>();
      flat[i] = x0;
      double fd = (ep - em) / (2 * eps);
      double an = gflat[i].item<double>();
      err2 += (fd - an) * (fd - an);
      norm2 += an * an;
    }
  };
  torch::NoGradGuard ng;
  check(aa, aag.grad());
  check(ob, obg.grad());
  INFO("gradient norm " << std::sqrt(norm2) << ", FD error norm " << std::sqrt(err2));
  REQUIRE(norm2 > 1e-6);
  CHECK(std::sqrt(err2) < 1e-2 * std::sqrt(norm2));
}

TEST_CASE("fused FK equals the op-by-op FK, values and gradients", "[torch]") {
  Character c = test::synthetic_character();
  HumanoidMap partial = test::synthetic_map();
  partial.joint[ci(Canon::Spine2)] = -1;
  partial.joint[ci(Canon::LeftToeBase)] = -1;
  std::mt19937 g(9);
  for (const HumanoidMap& map : {test::synthetic_map(), partial}) {
    en::TorchRig tr = en::TorchRig::build(build_canon_rig(c, map));
    std::vector<CanonPose> poses;
    for (int n = 0; n < 3; ++n)
      poses.push_back(random_pose(g, 2.0f));
    Tensor L = en::pose_rotations(poses), H = en::pose_hips(poses);
    Tensor wr = torch::randn({3, kCanonCount, 3, 3}), wp = torch::randn({3, kCanonCount, 3});
    Tensor grads[2][2];
    for (int v = 0; v < 2; ++v) {
      Tensor l = L.clone().requires_grad_(true), h = H.clone().requires_grad_(true);
      en::CanonFk fk = v == 0 ? en::canon_fk(tr, l, h) : en::canon_fk_ops(tr, l, h);
      ((fk.rot * wr).sum() + (fk.pos * wp).sum()).backward();
      grads[v][0] = l.grad();
      grads[v][1] = h.grad();
      if (v == 1) {
        en::CanonFk fused = en::canon_fk(tr, L, H);
        CHECK(max_abs(fused.rot - fk.rot.detach()) < 1e-6f);
        CHECK(max_abs(fused.pos - fk.pos.detach()) < 1e-6f);
      }
    }
    CHECK(max_abs(grads[0][0] - grads[1][0]) < 1e-4f);
    CHECK(max_abs(grads[0][1] - grads[1][1]) < 1e-4f);
  }
  en::TorchRig tr = en::TorchRig::build(build_canon_rig(c, test::synthetic_map()));
  CHECK_THROWS_AS(en::canon_fk(tr, torch::zeros({1, 21, 3, 3}), torch::zeros({1, 3})), Error);
}

TEST_CASE("batched FK equals frame-by-frame FK", "[torch]") {
  Character c = test::synthetic_character();
  CanonRig rig = build_canon_rig(c, test::synthetic_map());
  en::TorchRig tr = en::TorchRig::build(rig);
  std::mt19937 g(5);
  std::vector<CanonPose> poses;
  for (int n = 0; n < 6; ++n)
    poses.push_back(random_pose(g, 1.5f));
  // [B, T] = [2, 3] flattened to N = 6.
  en::CanonFk all = en::canon_fk(tr, en::pose_rotations(poses), en::pose_hips(poses));
  for (int n = 0; n < 6; ++n) {
    en::CanonFk one = en::canon_fk(tr, en::pose_rotations({poses[n]}), en::pose_hips({poses[n]}));
    CHECK(max_abs(one.pos[0] - all.pos[n]) < 1e-6f);
    CHECK(max_abs(one.rot[0] - all.rot[n]) < 1e-6f);
  }
}
