// The per-frame optimiser (retarget/torch/frame_optimizer.h) through its plain interface:
// identity retarget, forced contact, penetration, both solvers, bad input.
#include "engine/core/error.h"
#include "retarget/torch/frame_optimizer.h"
#include "tests/support.h"
#include "tests/torch/synthetic.h"

#include <cmath>
#include <limits>

using namespace tactile;

namespace {

struct Fixture {
  Character c = test::synthetic_character();
  CanonRig rig = build_canon_rig(c, test::synthetic_map());
  std::shared_ptr<const GeodesicTable> table = std::make_shared<GeodesicTable>(c.mesh);
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

float pose_distance(const CanonPose& a, const CanonPose& b) {
  float d = (a.hips - b.hips).norm();
  for (int k = 0; k < kCanonCount; ++k)
    d = std::max(d, (a.local[k].toRotationMatrix() - b.local[k].toRotationMatrix()).norm());
  return d;
}

float vertex_distance(const CanonRig& rig, const CanonPose& p, uint32_t a, uint32_t b) {
  std::vector<Vec3> v;
  canon_skin(rig, canon_fk(rig, p), v);
  return (v[a] - v[b]).norm();
}

} // namespace

TEST_CASE("identity retarget: zero E_weak and E_ee, and the optimiser does not move", "[torch]") {
  Fixture& f = fixture();
  std::vector<CanonPose> src = test::synthetic_wave_poses(f.rig, 8);
  std::vector<SourceFrame> frames = source_frames(f.rig, f.rig, src);
  RetargetSettings s;
  s.method = Method::Optimize;
  for (FrameSolver solver : {FrameSolver::Adam, FrameSolver::Lbfgs}) {
    FrameOptimizerOptions o;
    o.solver = solver;
    FrameOptimizer opt(f.c, f.rig, f.rig, s, o, f.table);
    std::vector<CanonPose> out;
    for (size_t t = 0; t < frames.size(); ++t) {
      FrameInputs in;
      in.source = frames[t];
      in.foot_contact = {true, true, true, true}; // feet planted on their rest height
      in.previous = t ? &out.back() : nullptr;
      CanonPose warm =
          t ? warm_start_from(out.back(), frames[t - 1], frames[t]) : frames[0].reference;
      EnergyBreakdown e = opt.evaluate(in, warm);
      CHECK(e.weak_rotation < 1e-10);
      CHECK(e.weak_root < 1e-10);
      CHECK(e.ee < 1e-10);
      CHECK(e.foot < 1e-10);
      CHECK(e.penetration == 0);
      CHECK(e.colliding_pairs == 0);
      CanonPose p = opt.solve(in, warm);
      CHECK(opt.last_stats().iterations == 0);
      CHECK(pose_distance(p, warm) == 0.0f);
      CHECK(pose_distance(p, src[t]) < 1e-5f);
      out.push_back(p);
    }
  }
}

TEST_CASE("optimize lowers E_full on a frame with a forced contact", "[torch]") {
  Fixture& f = fixture();
  // The T-pose; the two hands (1.6 m apart) must touch.
  CanonPose tpose;
  tpose.hips = f.rig.rest_pos[ci(Canon::Hips)];
  std::vector<SourceFrame> frames = source_frames(f.rig, f.rig, {tpose});
  const uint32_t lh = test::box_vertex(test::side_box(0, test::kBoxHand), 6);
  const uint32_t rh = test::box_vertex(test::side_box(1, test::kBoxHand), 6);
  FrameInputs in;
  in.source = frames[0];
  in.contacts = {{lh, rh}};
  RetargetSettings s;
  s.method = Method::Optimize;
  s.weights.lambda = 10;
  // A 1.6 m gap closed in 60 iterations: a light rotation prior (the default, 10, holds the
  // arms near the source pose on purpose).
  s.weights.rho = 1;
  s.iterations = 60;
  s.step = 0.03;
  for (FrameSolver solver : {FrameSolver::Adam, FrameSolver::Lbfgs}) {
    FrameOptimizerOptions o;
    o.solver = solver;
    FrameOptimizer opt(f.c, f.rig, f.rig, s, o, f.table);
    EnergyBreakdown before = opt.evaluate(in, tpose);
    CanonPose p = opt.solve(in, tpose);
    EnergyBreakdown after = opt.evaluate(in, p);
    INFO("solver " << int(solver) << ": E_full " << before.total << " -> " << after.total
                   << ", hand distance " << vertex_distance(f.rig, tpose, lh, rh) << " -> "
                   << vertex_distance(f.rig, p, lh, rh));
    CHECK(before.j2j > 2.0);
    CHECK(after.total < 0.5 * before.total);
    CHECK(vertex_distance(f.rig, p, lh, rh) < 0.7f * vertex_distance(f.rig, tpose, lh, rh));
    CHECK(opt.last_stats().energy_end < opt.last_stats().energy_start);
    // Adam: one evaluation per iteration (+1 for the start); L-BFGS: `iterations` bounds the
    // evaluations but its strong-Wolfe line search may finish a step with a few more.
    if (solver == FrameSolver::Adam)
      CHECK(opt.last_stats().evaluations <= s.iterations + 1);
    else
      CHECK(opt.last_stats().evaluations <= s.iterations + s.iterations / 10 + 2);
  }
}

TEST_CASE("optimize lowers E_full and E_int on a penetrating frame", "[torch]") {
  Fixture& f = fixture();
  CanonPose pen = test::synthetic_penetrating_pose(f.rig);
  std::vector<SourceFrame> frames = source_frames(f.rig, f.rig, {pen});
  FrameInputs in;
  in.source = frames[0];
  RetargetSettings s;
  s.method = Method::Optimize;
  s.weights.beta = 10;
  s.iterations = 40;
  s.step = 0.02;
  for (FrameSolver solver : {FrameSolver::Adam, FrameSolver::Lbfgs}) {
    FrameOptimizerOptions o;
    o.solver = solver;
    FrameOptimizer opt(f.c, f.rig, f.rig, s, o, f.table);
    EnergyBreakdown before = opt.evaluate(in, frames[0].reference);
    REQUIRE(before.colliding_pairs > 0);
    REQUIRE(before.penetration > 0);
    CanonPose p = opt.solve(in, frames[0].reference);
    EnergyBreakdown after = opt.evaluate(in, p);
    INFO("solver " << int(solver) << ": E_full " << before.total << " -> " << after.total
                   << ", E_int " << before.penetration << " -> " << after.penetration << ", pairs "
                   << before.colliding_pairs << " -> " << after.colliding_pairs);
    CHECK(after.total < before.total);
    CHECK(after.penetration < 0.5 * before.penetration);
    CHECK(opt.last_stats().detections >= 1);
    CHECK(opt.last_stats().skinned_vertices > 0);
    CHECK(opt.last_stats().skinned_vertices < f.c.mesh.vertex_count());
  }
  // The settings' re-detection interval (0: the default, 10): steps 0, n, 2n, ... plus the
  // final verification, fewer if the solve stops early.
  int detections[3] = {};
  const int intervals[3] = {0, 10, 4};
  for (int k = 0; k < 3; ++k) {
    s.redetect = intervals[k];
    FrameOptimizer opt(f.c, f.rig, f.rig, s, {}, f.table);
    opt.solve(in, frames[0].reference);
    detections[k] = opt.last_stats().detections;
    INFO("redetect " << intervals[k] << ": " << opt.last_stats().iterations << " iterations");
    const int every = intervals[k] ? intervals[k] : 10;
    CHECK(detections[k] <= (s.iterations + every - 1) / every + 1);
  }
  CHECK(detections[0] == detections[1]);
  CHECK(detections[2] > detections[1]);
}

TEST_CASE("frame optimizer refuses bad settings and inputs", "[torch]") {
  Fixture& f = fixture();
  RetargetSettings s;
  s.method = Method::Optimize;
  {
    RetargetSettings bad = s;
    bad.weights.lambda = -1;
    CHECK_THROWS_WITH(FrameOptimizer(f.c, f.rig, f.rig, bad, {}, f.table),
                      Catch::Contains("lambda must not be negative"));
    bad = s;
    bad.iterations = 0;
    CHECK_THROWS_WITH(FrameOptimizer(f.c, f.rig, f.rig, bad, {}, f.table),
                      Catch::Contains("iterations"));
    bad = s;
    bad.step = -0.01;
    CHECK_THROWS_WITH(FrameOptimizer(f.c, f.rig, f.rig, bad, {}, f.table), Catch::Contains("step"));
    bad = s;
    bad.root_step = -0.5;
    CHECK_THROWS_WITH(FrameOptimizer(f.c, f.rig, f.rig, bad, {}, f.table),
                      Catch::Contains("root step must not be negative"));
    FrameOptimizerOptions o;
    o.redetect_every = -2;
    CHECK_THROWS_WITH(FrameOptimizer(f.c, f.rig, f.rig, s, o, f.table),
                      Catch::Contains("redetect_every"));
  }
  FrameOptimizer opt(f.c, f.rig, f.rig, s, {}, f.table);
  CanonPose tpose;
  tpose.hips = f.rig.rest_pos[ci(Canon::Hips)];
  FrameInputs in;
  in.source = source_frames(f.rig, f.rig, {tpose})[0];
  in.contacts = {{0, uint32_t(f.c.mesh.vertex_count())}};
  CHECK_THROWS_WITH(opt.solve(in, tpose), Catch::Contains("out of range"));
  CHECK_THROWS_AS(opt.evaluate(in, tpose), Error);
  in.contacts.clear();
  CanonPose nan = tpose;
  nan.hips.x() = std::numeric_limits<float>::quiet_NaN();
  CHECK_THROWS_WITH(opt.solve(in, nan), Catch::Contains("non-finite"));
  // A geodesic table of another mesh.
  Character small = f.c;
  small.mesh.positions.resize(8);
  small.mesh.triangles.resize(12);
  auto other = std::make_shared<GeodesicTable>(small.mesh);
  CHECK_THROWS_WITH(FrameOptimizer(f.c, f.rig, f.rig, s, {}, other),
                    Catch::Contains("geodesic table"));
}
