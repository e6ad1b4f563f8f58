// Benchmark of the per-frame optimiser on real files (hidden: run it by name,
//   test_torch "[.bench]"
// ). Source: CMU 02_10 "wash self" (hands rubbing the body), resampled to 30 fps; target: the
// GDQuest mannequin (10366 vertices). Contact pairs: the target's hand vertices that come
// within 3 cm (at 1.8 m) of another body part in the copy pose (the 3 closest pairs per hand
// and part), so the optimiser has to bring near-touches into contact while E_int keeps the
// hands out of the body. Foot contacts: the thresholds of DESIGN.md on the copy pose.
// Prints frames/s and mean energies per configuration; asserts nothing about speed.
// Environment: TACTILE_BENCH_FRAMES (default 60), TACTILE_BENCH_START (default 200, in 30 fps
// frames), TACTILE_BENCH_WEIGHTS "lambda,beta,gamma,omega,rho" (default the settings' own),
// TACTILE_BENCH_CONFIGS (comma list of config names; default all).
#include "engine/geometry/collision.h"
#include "engine/io/io.h"
#include "retarget/penetration/cone_field.h"
#include "retarget/torch/frame_optimizer.h"
#include "tests/support.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <map>
#include <sstream>

using namespace tactile;

namespace {

int env_int(const char* name, int def) {
  const char* v = std::getenv(name);
  return v ? std::atoi(v) : def;
}

struct Case {
  Character target;
  CanonRig target_rig, source_rig;
  std::vector<SourceFrame> frames;
  std::vector<FrameInputs> inputs; // previous pointers filled per run
  std::shared_ptr<const GeodesicTable> table;
};

// Canonical owner with the largest weight per vertex.
std::vector<int> vertex_owner(const CanonRig& rig) {
  std::vector<int> g(rig.skin_joint.size(), -1);
  for (size_t v = 0; v < g.size(); ++v) {
    float best = 0;
    for (int i = 0; i < Skin::kMaxInfluences; ++i) {
      if (rig.skin_joint[v][i] == -2) break;
      if (rig.skin_weight[v][i] > best) best = rig.skin_weight[v][i], g[v] = rig.skin_joint[v][i];
    }
  }
  return g;
}

Case load_case(int start, int count) {
  Case c;
  Asset t = load_asset(test::data_path("characters/gdquest_mannequiny/mannequiny-0.3.0.glb"));
  c.target = t.character;
  c.target_rig = build_canon_rig(c.target, map_humanoid(c.target.skeleton));
  Asset s = load_asset(test::data_path("motions/cmu/cmu_02_10_wash_self.bvh"));
  Motion m = resample(s.clips.at(0), 30.0f);
  c.source_rig = build_source_rig(s.character, map_humanoid(s.character.skeleton), m);
  std::vector<CanonPose> all = canon_poses_from_motion(s.character.skeleton, c.source_rig, m);
  start = std::min(start, int(all.size()) - 2);
  count = std::min(count, int(all.size()) - start);
  std::vector<CanonPose> poses(all.begin() + start, all.begin() + start + count);
  c.frames = source_frames(c.source_rig, c.target_rig, poses);

  auto t0 = std::chrono::steady_clock::now();
  c.table = std::make_shared<GeodesicTable>(c.target.mesh);
  double geo_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("target %s: %d vertices, %d triangles; geodesic table %.2f s\n",
              c.target.name.c_str(), c.target.mesh.vertex_count(), c.target.mesh.triangle_count(),
              geo_s);

  // Contact pairs from the copy pose: groups 0 = left hand, 1 = right hand, 2 = torso, legs
  // and head; the arms are not tested (a hand is always near its own forearm).
  std::vector<int> owner = vertex_owner(c.target_rig);
  auto group_of = [&](int v) {
    int o = owner[v];
    if (o == ci(Canon::LeftHand)) return 0;
    if (o == ci(Canon::RightHand)) return 1;
    for (Canon a : {Canon::LeftShoulder, Canon::LeftArm, Canon::LeftForeArm, Canon::RightShoulder,
                    Canon::RightArm, Canon::RightForeArm})
      if (o == ci(a)) return -1;
    return o < 0 ? -1 : 2;
  };
  std::vector<int> tri_group;
  for (const auto& f : c.target.mesh.triangles) {
    int g = group_of(f[0]);
    tri_group.push_back(g == group_of(f[1]) && g == group_of(f[2]) ? g : -1);
  }
  GroupFilter filter(3);
  filter.allow(0, 1), filter.allow(0, 2), filter.allow(1, 2);
  CollisionDetector det(c.target.mesh.positions, c.target.mesh.triangles, tri_group, filter);
  const float scale = c.target_rig.height / 1.8f;
  std::vector<Vec3> pos;
  std::array<Vec3, 4> prev_feet;
  prev_feet.fill(Vec3::Zero());
  int contact_frames = 0, pairs_total = 0, foot_total = 0;
  for (size_t f = 0; f < c.frames.size(); ++f) {
    FrameInputs in;
    in.source = c.frames[f];
    CanonWorld w = canon_fk(c.target_rig, in.source.reference);
    canon_skin(c.target_rig, w, pos);
    det.update(pos);
    auto near = det.near_vertices(0.03f * scale);
    std::map<std::pair<int, int>, std::vector<NearVertexPair>> by_groups;
    for (const auto& p : near)
      by_groups[{group_of(p.first), group_of(p.second)}].push_back(p);
    for (auto& [key, list] : by_groups) {
      std::sort(list.begin(), list.end(), [](const NearVertexPair& a, const NearVertexPair& b) {
        return a.distance < b.distance;
      });
      for (size_t i = 0; i < list.size() && i < 3; ++i)
        in.contacts.emplace_back(list[i].first, list[i].second);
    }
    contact_frames += !in.contacts.empty();
    pairs_total += int(in.contacts.size());
    for (int j = 0; j < 4; ++j) {
      Vec3 p = w.pos[ci(kFootCanonJoints[j])];
      float rest = (j % 2 == 0 ? c.target_rig.heel_height : c.target_rig.toe_height)[j / 2];
      float height = p.y() - c.target_rig.ground - rest;
      float disp = f ? (p - prev_feet[j]).norm() : 0.0f;
      bool toe = j % 2 == 1;
      in.foot_contact[j] = disp <= 0.01f * scale && (!toe || height <= 0.03f * scale);
      foot_total += in.foot_contact[j];
      prev_feet[j] = p;
    }
    c.inputs.push_back(in);
  }
  std::printf("%zu frames (30 fps, from %d): %d with contacts, %.1f pairs per contact frame, "
              "%.2f foot flags per frame\n",
              c.frames.size(), start, contact_frames,
              contact_frames ? double(pairs_total) / contact_frames : 0.0,
              double(foot_total) / c.frames.size());
  return c;
}

struct Config {
  std::string name;
  FrameOptimizerOptions options;
  bool carry = true; // warm_start_from (else warm_start_previous)
  int iterations = 30;
};

void add(EnergyBreakdown& sum, const EnergyBreakdown& e) {
  sum.j2j += e.j2j, sum.penetration += e.penetration, sum.foot += e.foot;
  sum.weak_rotation += e.weak_rotation, sum.weak_root += e.weak_root, sum.ee += e.ee;
  sum.total += e.total, sum.colliding_pairs += e.colliding_pairs;
}

// Jitter: mean over frames t >= 2 and canonical joints of |p_t - 2 p_t-1 + p_t-2| in mm.
double acceleration_mm(const CanonRig& rig, const std::vector<CanonPose>& poses) {
  double sum = 0;
  int n = 0;
  std::vector<CanonWorld> w;
  for (const CanonPose& p : poses)
    w.push_back(canon_fk(rig, p));
  for (size_t t = 2; t < w.size(); ++t)
    for (int k = 0; k < kCanonCount; ++k, ++n)
      sum += (w[t].pos[k] - 2 * w[t - 1].pos[k] + w[t - 2].pos[k]).norm();
  return n ? 1000 * sum / n : 0;
}

void print_row(const std::string& name, double fps, const EnergyBreakdown& s, int n, double acc,
               const std::string& extra) {
  std::printf("%-22s %8.2f  %10.4g %10.4g %10.4g %10.4g %10.4g %10.4g %10.4g %7.1f %7.2f  %s\n",
              name.c_str(), fps, s.total / n, s.j2j / n, s.penetration / n, s.foot / n,
              s.weak_rotation / n, s.weak_root / n, s.ee / n, double(s.colliding_pairs) / n, acc,
              extra.c_str());
}

} // namespace

TEST_CASE("bench: per-frame optimiser on wash-self -> mannequin", "[.bench][torch]") {
  REQUIRE_SHARED_DATA();
  Case c = load_case(env_int("TACTILE_BENCH_START", 200), env_int("TACTILE_BENCH_FRAMES", 60));
  RetargetSettings settings;
  settings.method = Method::Optimize;
  if (const char* w = std::getenv("TACTILE_BENCH_WEIGHTS")) {
    std::stringstream ss(w);
    char comma;
    EnergyWeights& e = settings.weights;
    ss >> e.lambda >> comma >> e.beta >> comma >> e.gamma >> comma >> e.omega >> comma >> e.rho;
  }
  if (const char* st = std::getenv("TACTILE_BENCH_STEP")) settings.step = std::atof(st);
  const EnergyWeights& w = settings.weights;
  std::printf("weights lambda %g beta %g gamma %g omega %g rho %g sigma %g geodesic %d; step %g\n",
              w.lambda, w.beta, w.gamma, w.omega, w.rho, w.sigma, int(w.geodesic), settings.step);

  std::vector<Config> configs;
  auto cfg = [&](std::string name, FrameSolver s, int threads, int redetect, bool carry,
                 int iters = 30, bool verify = true) {
    Config k;
    k.name = std::move(name);
    k.options.solver = s;
    k.options.threads = threads;
    k.options.redetect_every = redetect;
    k.carry = carry;
    k.iterations = iters;
    k.options.verify_final = verify;
    configs.push_back(k);
  };
  cfg("adam", FrameSolver::Adam, 1, 10, true);
  cfg("adam-noverify", FrameSolver::Adam, 1, 10, true, 30, false);
  cfg("adam-2threads", FrameSolver::Adam, 2, 10, true);
  cfg("adam-detect-once", FrameSolver::Adam, 1, 0, true);
  cfg("adam-detect-5", FrameSolver::Adam, 1, 5, true);
  cfg("adam-warm-previous", FrameSolver::Adam, 1, 10, false);
  cfg("adam-100", FrameSolver::Adam, 1, 10, true, 100);
  cfg("lbfgs", FrameSolver::Lbfgs, 1, 10, true);
  cfg("lbfgs-noverify", FrameSolver::Lbfgs, 1, 10, true, 30, false);
  cfg("lbfgs-detect-once", FrameSolver::Lbfgs, 1, 0, true);
  cfg("lbfgs-100", FrameSolver::Lbfgs, 1, 25, true, 100);
  std::string only =
      std::getenv("TACTILE_BENCH_CONFIGS") ? std::getenv("TACTILE_BENCH_CONFIGS") : "";

  std::printf("\n%-22s %8s  %10s %10s %10s %10s %10s %10s %10s %7s %7s\n", "config", "frames/s",
              "E_full", "E_j2j", "E_int", "E_foot", "rot", "root", "E_ee", "pairs", "acc mm");
  // The copy baseline scored with the same energy (its previous frame = the copy's).
  {
    FrameOptimizer scorer(c.target, c.target_rig, c.source_rig, settings, {}, c.table);
    std::printf("(%d triangle pairs intersect in the bind pose and are skipped)\n",
                scorer.rest_intersection_count());
    EnergyBreakdown sum;
    for (size_t f = 0; f < c.inputs.size(); ++f) {
      FrameInputs in = c.inputs[f];
      in.previous = f ? &c.frames[f - 1].reference : nullptr;
      add(sum, scorer.evaluate(in, c.frames[f].reference));
    }
    std::vector<CanonPose> copy;
    for (const SourceFrame& f : c.frames)
      copy.push_back(f.reference);
    print_row("copy", 0, sum, int(c.inputs.size()), acceleration_mm(c.target_rig, copy), "");
  }
  for (const Config& k : configs) {
    if (!only.empty() && ("," + only + ",").find("," + k.name + ",") == std::string::npos) continue;
    RetargetSettings s = settings;
    s.iterations = k.iterations;
    FrameOptimizer opt(c.target, c.target_rig, c.source_rig, s, k.options, c.table);
    std::vector<CanonPose> out;
    out.reserve(c.inputs.size());
    double evals = 0, detections = 0, skinned = 0, t_det = 0, t_en = 0, t_step = 0;
    auto t0 = std::chrono::steady_clock::now();
    std::clock_t c0 = std::clock();
    for (size_t f = 0; f < c.inputs.size(); ++f) {
      FrameInputs in = c.inputs[f];
      in.previous = f ? &out.back() : nullptr;
      CanonPose warm = f == 0    ? c.frames[0].reference
                       : k.carry ? warm_start_from(out.back(), c.frames[f - 1], c.frames[f])
                                 : warm_start_previous(out.back(), c.frames[f]);
      out.push_back(opt.solve(in, warm));
      evals += opt.last_stats().evaluations;
      detections += opt.last_stats().detections;
      skinned += opt.last_stats().skinned_vertices;
      t_det += opt.last_stats().detect_seconds;
      t_en += opt.last_stats().energy_seconds;
      t_step += opt.last_stats().step_seconds;
    }
    double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    double cpu = double(std::clock() - c0) / CLOCKS_PER_SEC;
    EnergyBreakdown sum;
    for (size_t f = 0; f < c.inputs.size(); ++f) {
      FrameInputs in = c.inputs[f];
      in.previous = f ? &out[f - 1] : nullptr;
      add(sum, opt.evaluate(in, out[f]));
    }
    const double n = double(c.inputs.size());
    char extra[256];
    std::snprintf(extra, sizeof extra,
                  "cpu %.1f ms/frame (wall: detect %.1f, energy %.1f, step %.1f); evals %.1f, "
                  "detections %.1f, skinned %.0f per frame",
                  1000 * cpu / n, 1000 * t_det / n, 1000 * t_en / n, 1000 * t_step / n, evals / n,
                  detections / n, skinned / n);
    print_row(k.name, n / secs, sum, int(n), acceleration_mm(c.target_rig, out), extra);
  }
}

TEST_CASE("analysis: colliding pairs of the copy pose", "[.analysis][torch]") {
  REQUIRE_SHARED_DATA();
  Case c = load_case(env_int("TACTILE_BENCH_START", 200), 2);
  std::vector<int> owner = vertex_owner(c.target_rig);
  std::printf("parts: %zu\n", c.target.mesh.part_names.size());
  for (auto& n : c.target.mesh.part_names)
    std::printf("  part %s\n", n.c_str());
  CollisionDetector det(c.target.mesh);
  det.update(c.target.mesh.positions);
  auto rest = det.intersecting();
  std::vector<Vec3> pos;
  canon_skin(c.target_rig, canon_fk(c.target_rig, c.frames[0].reference), pos);
  det.update(pos);
  auto now = det.intersecting();
  std::vector<TrianglePair> fresh;
  std::set_difference(now.begin(), now.end(), rest.begin(), rest.end(), std::back_inserter(fresh));
  std::map<std::pair<std::string, std::string>, std::pair<int, double>> by;
  std::vector<float> w;
  penetration_weights(*c.table, c.target.mesh.triangles, fresh, {}, w);
  for (size_t i = 0; i < fresh.size(); ++i) {
    auto o = [&](uint32_t t) {
      int v = c.target.mesh.triangles[t][0];
      int ow = owner[v];
      return std::string(ow >= 0 ? kCanonName[ow] : "static") + "/" +
             std::to_string(c.target.mesh.part[v]);
    };
    auto k = std::make_pair(o(fresh[i].first), o(fresh[i].second));
    if (k.first > k.second) std::swap(k.first, k.second);
    by[k].first++;
    by[k].second += w[i];
  }
  std::printf("rest %zu, now %zu, fresh %zu\n", rest.size(), now.size(), fresh.size());
  for (auto& [k, v] : by)
    std::printf("  %-24s %-24s %5d  mean w %.3f\n", k.first.c_str(), k.second.c_str(), v.first,
                v.second / v.first);
}
