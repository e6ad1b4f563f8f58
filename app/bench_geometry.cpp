// `tactile bench geometry`: collision detection frames/s on a 20k-triangle posed mesh, the
// proximity query, E_int with its gradient, and the geodesic precompute at 20k vertices.
//
// Meshes: a generated character (engine/generator) of 10002 vertices = 20000 triangles, posed
// over 60 frames from the T-pose to arms pressed into the torso (forearms bent, spine bent
// forward), so the later frames hold real self-intersections; and, when the shared data is
// there, the shared mannequin (gdquest_mannequiny, 13932 triangles) refined to 20000 triangles
// by splitting its longest interior edges, posed over its own clips (its body segments overlap
// by design: thousands of intersecting pairs per frame, a harsher load). The geodesic figures
// use a generated character of 20000 vertices.
//
// Times are wall-clock medians; the CPU time (all threads) is reported beside them because the
// machine may be shared (a loaded machine stretches wall time, not CPU time).
#include "app/bench.h"
#include "engine/core/error.h"
#include "engine/core/kinematics.h"
#include "engine/generator/character.h"
#include "engine/geometry/collision.h"
#include "engine/geometry/geodesic.h"
#include "engine/io/io.h"
#include "retarget/penetration/cone_field.h"

#include <algorithm>
#include <filesystem>
#include <map>

namespace {

using namespace tactile;
namespace fs = std::filesystem;

/// 60 frames from the T-pose to arms lowered by 86 degrees into the torso.
Motion arms_down(const Skeleton& s, int frames) {
  Motion m = Motion::rest_pose(s, frames, 30);
  const int la = s.find("LeftArm"), ra = s.find("RightArm"), lf = s.find("LeftForeArm"),
            rf = s.find("RightForeArm"), sp = s.find("Spine1");
  if (la < 0 || ra < 0) throw Error("bench geometry: generated skeleton has no LeftArm/RightArm");
  for (int f = 0; f < frames; ++f) {
    const float a = 1.5f * float(f) / float(std::max(1, frames - 1));
    auto turn = [&](int j, float angle, const Vec3& axis) {
      if (j >= 0) m.rotation(f, j) = s.rest[j].rotation * Quat(Eigen::AngleAxisf(angle, axis));
    };
    turn(la, -a, Vec3::UnitZ());
    turn(ra, a, Vec3::UnitZ());
    turn(lf, a, Vec3::UnitY());
    turn(rf, -a, Vec3::UnitY());
    turn(sp, 0.5f * a, Vec3::UnitX());
  }
  return m;
}

/// Splits the longest interior edges (two triangles each) until the mesh has `target`
/// triangles; new vertices take the averaged skin weights of the edge's ends.
void refine(Mesh& m, Skin& skin, int target) {
  while (m.triangle_count() < target) {
    std::map<std::pair<uint32_t, uint32_t>, std::vector<int>> edges;
    for (int f = 0; f < m.triangle_count(); ++f)
      for (int k = 0; k < 3; ++k)
        edges[std::minmax(m.triangles[f][k], m.triangles[f][(k + 1) % 3])].push_back(f);
    std::vector<std::pair<float, std::pair<uint32_t, uint32_t>>> order;
    for (const auto& [e, fs] : edges)
      if (fs.size() == 2)
        order.push_back({(m.positions[e.first] - m.positions[e.second]).norm(), e});
    std::sort(order.rbegin(), order.rend());
    std::vector<char> touched(size_t(m.triangle_count()), 0);
    int splits = 0;
    for (const auto& [len, e] : order) {
      if (m.triangle_count() >= target) break;
      const std::vector<int>& fs = edges[e];
      if (touched[size_t(fs[0])] || touched[size_t(fs[1])]) continue;
      const uint32_t a = e.first, b = e.second, v = uint32_t(m.positions.size());
      m.positions.push_back(0.5f * (m.positions[a] + m.positions[b]));
      if (!m.part.empty()) m.part.push_back(m.part[a]);
      if (!m.normals.empty()) m.normals.push_back((m.normals[a] + m.normals[b]).normalized());
      std::map<int, float> w;
      for (int k = 0; k < Skin::kMaxInfluences; ++k) {
        w[skin.joints[a][k]] += 0.5f * skin.weights[a][k];
        w[skin.joints[b][k]] += 0.5f * skin.weights[b][k];
      }
      std::vector<std::pair<float, int>> sorted;
      for (const auto& [j, x] : w)
        if (x > 0) sorted.push_back({x, j});
      std::sort(sorted.rbegin(), sorted.rend());
      std::array<int, Skin::kMaxInfluences> J{};
      std::array<float, Skin::kMaxInfluences> W{};
      for (size_t k = 0; k < sorted.size() && k < size_t(Skin::kMaxInfluences); ++k)
        J[k] = sorted[k].second, W[k] = sorted[k].first;
      skin.joints.push_back(J);
      skin.weights.push_back(W);
      for (int f : fs) {
        touched[size_t(f)] = 1;
        const auto t = m.triangles[size_t(f)];
        int k = 0;
        while (!((t[k] == a && t[(k + 1) % 3] == b) || (t[k] == b && t[(k + 1) % 3] == a)))
          ++k;
        const uint32_t p = t[k], q = t[(k + 1) % 3], r = t[(k + 2) % 3];
        m.triangles[size_t(f)] = {p, v, r};
        m.triangles.push_back({v, q, r});
        touched.push_back(1);
      }
      ++splits;
    }
    if (!splits) break;
  }
  skin.normalize();
}

struct FrameTimes {
  double wall_ms = 0, cpu_ms = 0, pairs = 0, exact = 0;
};

/// Poses every frame first (not timed), then times update() + intersecting() per frame over
/// `runs` passes; medians over all timed frames. With exclude_rest, the pairs intersecting in
/// the bind pose are excluded first (CollisionDetector::set_excluded_pairs, as the penetration
/// metric does).
FrameTimes time_collision(const Character& c, const std::vector<const Motion*>& clips,
                          int frames_per_clip, int runs, bool exclude_rest = false) {
  std::vector<std::vector<Vec3>> posed;
  for (const Motion* m : clips) {
    const int step = std::max(1, m->frames / std::max(1, frames_per_clip));
    for (int f = 0; f < m->frames; f += step) {
      posed.emplace_back();
      pose_mesh(c, *m, f, posed.back(), nullptr);
    }
  }
  CollisionDetector d(c.mesh);
  if (exclude_rest) {
    d.update(c.mesh.positions);
    d.set_excluded_pairs(d.intersecting());
  }
  std::vector<TrianglePair> pairs;
  std::vector<double> wall, cpu;
  double found = 0, exact = 0;
  for (int r = 0; r < std::max(1, runs); ++r)
    for (const auto& p : posed) {
      const double c0 = bench::process_cpu_ms(), w0 = bench::wall_ms();
      d.update(p);
      d.intersecting(pairs);
      wall.push_back(bench::wall_ms() - w0);
      cpu.push_back(bench::process_cpu_ms() - c0);
      found += double(pairs.size());
      exact += double(d.last_stats().exact_tests);
    }
  const double n = double(wall.size());
  return {bench::median(wall), bench::median(cpu), found / n, exact / n};
}

void bench_geometry(const bench::Options& o, bench::Report& r) {
  const int tri_vertices = o.quick ? 1502 : 10002; // closed genus 0: 2V - 4 triangles
  const int geo_vertices = o.quick ? 3000 : 20000;
  gen::CharacterOptions co;
  co.vertices = tri_vertices;
  const Character body = gen::make_character(gen::BodyParams{}, co);
  const Motion motion = arms_down(body.skeleton, o.quick ? 10 : 60);

  // Collision on the generated character.
  const FrameTimes g = time_collision(body, {&motion}, motion.frames, o.runs);
  const std::string gname = std::to_string(body.mesh.triangle_count()) + "-triangle generated";
  r.add("collision_fps", g.wall_ms > 0 ? 1000.0 / g.wall_ms : 0, "fps",
        "update + intersecting per frame, median, " + gname + " character, arms into torso");
  r.add("collision_ms", g.wall_ms, "ms", "median wall time per frame (same)");
  r.add("collision_cpu_ms", g.cpu_ms, "ms", "median CPU time per frame, all threads (same)");
  r.add("collision_pairs", g.pairs, "", "mean intersecting triangle pairs per frame (same)");
  r.add("collision_exact_tests", g.exact, "", "mean exact triangle tests per frame (same)");

  // Proximity and E_int on the most penetrating frame.
  {
    std::vector<Vec3> pos;
    pose_mesh(body, motion, motion.frames - 1, pos, nullptr);
    CollisionDetector d(body.mesh);
    d.update(pos);
    const double near_ms = bench::median_ms(o.runs, [&] {
      d.update(pos); // force a rebuild each run
      d.near_vertices(0.002f * body.height() / 1.38f);
    });
    r.add("proximity_ms", near_ms, "ms",
          "near_vertices(0.2 cm at 138 cm, scaled to the height) incl. the BVH rebuild, " + gname);
    PenetrationEnergy::Settings ps;
    ps.geodesic.landmarks = 64;
    PenetrationEnergy pe(body.mesh, ps);
    std::vector<float> grad(pos.size() * 3);
    size_t npairs = 0;
    const double eint_ms = bench::median_ms(o.runs, [&] {
      std::fill(grad.begin(), grad.end(), 0.0f);
      npairs = pe.evaluate(pos.data()->data(), grad.data()).pairs.size();
    });
    r.add("penetration_energy_ms", eint_ms, "ms",
          "PenetrationEnergy::evaluate with gradient (detection + weights + E_int), last frame, " +
              std::to_string(npairs) + " pairs");
  }

  // The shared mannequin refined to 20k triangles, over its clips.
  const fs::path mannequin =
      fs::path(o.data) / "characters/gdquest_mannequiny/mannequiny-0.3.0.glb";
  std::error_code ec;
  if (!o.quick && fs::exists(mannequin, ec)) {
    Asset a = load_asset(mannequin.string());
    refine(a.character.mesh, a.character.skin, 20000);
    std::vector<const Motion*> clips;
    for (const Motion& m : a.clips)
      clips.push_back(&m);
    if (clips.empty()) {
      a.clips.push_back(Motion::rest_pose(a.character.skeleton, 1, 30));
      clips.push_back(&a.clips.back());
    }
    const FrameTimes m = time_collision(a.character, clips, 20, o.runs);
    r.add("collision_fps_mannequin", m.wall_ms > 0 ? 1000.0 / m.wall_ms : 0, "fps",
          "same on the shared mannequin refined to " +
              std::to_string(a.character.mesh.triangle_count()) + " triangles, its clips");
    r.add("collision_cpu_ms_mannequin", m.cpu_ms, "ms", "median CPU time per frame (same)");
    r.add("collision_pairs_mannequin", m.pairs, "", "mean intersecting pairs per frame (same)");
    const FrameTimes x = time_collision(a.character, clips, 20, o.runs, true);
    r.add("collision_fps_mannequin_rest_excluded", x.wall_ms > 0 ? 1000.0 / x.wall_ms : 0, "fps",
          "same with the bind-pose intersecting pairs excluded (set_excluded_pairs)");
    r.add("collision_cpu_ms_mannequin_rest_excluded", x.cpu_ms, "ms",
          "median CPU time per frame (same)");
    r.add("collision_pairs_mannequin_rest_excluded", x.pairs, "",
          "mean intersecting pairs per frame (same)");
  } else {
    r.note("shared mannequin not measured (" + std::string(o.quick ? "--quick" : "file absent") +
           ")");
  }

  // Geodesic precompute at 20k vertices.
  co.vertices = geo_vertices;
  const Character big = gen::make_character(gen::BodyParams{}, co);
  {
    GeodesicSolver solver(big.mesh);
    std::vector<float> field;
    uint32_t src[1] = {0};
    const double fmm_ms = bench::median_ms(std::max(3, o.runs), [&] {
      solver.distances(src, field);
      src[0] = (src[0] + 997) % uint32_t(big.mesh.vertex_count());
    });
    r.add("geodesic_field_ms", fmm_ms, "ms",
          "one fast-marching distance field, " + std::to_string(big.mesh.vertex_count()) +
              " vertices");
  }
  std::vector<double> wall, cpu;
  GeodesicTable table;
  const int geo_runs = std::max(1, std::min(o.runs, 3));
  for (int k = 0; k < geo_runs; ++k) {
    const double c0 = bench::process_cpu_ms(), w0 = bench::wall_ms();
    table = GeodesicTable(big.mesh);
    wall.push_back(bench::wall_ms() - w0);
    cpu.push_back(bench::process_cpu_ms() - c0);
  }
  const std::string vname = std::to_string(big.mesh.vertex_count()) + " vertices";
  r.add("geodesic_precompute_s", bench::median(wall) / 1000.0, "s",
        "GeodesicTable (" + std::to_string(table.landmark_count()) + " landmarks), " + vname +
            ", median of " + std::to_string(geo_runs));
  r.add("geodesic_precompute_cpu_s", bench::median(cpu) / 1000.0, "s",
        "CPU time of the same, all threads");
  r.add("geodesic_eta_m", table.eta(), "m", "largest geodesic distance, " + vname);
  r.add("geodesic_covering_radius_m", table.covering_radius(), "m",
        "largest vertex-to-nearest-landmark distance (bounds the lookup error at ~2x)");
  {
    // Lookup error against full fast-marching fields from 8 sources (every 7th vertex).
    GeodesicSolver solver(big.mesh);
    std::vector<float> exact;
    double sum = 0, worst = 0;
    size_t n = 0;
    for (uint32_t k = 0; k < 8; ++k) {
      const uint32_t src[1] = {(k * 2654435761u) % uint32_t(big.mesh.vertex_count())};
      solver.distances(src, exact);
      for (uint32_t v = 0; v < uint32_t(exact.size()); v += 7) {
        const double e = std::abs(double(table.distance(src[0], v)) - exact[v]) / table.eta();
        sum += e, worst = std::max(worst, e), ++n;
      }
    }
    r.add("geodesic_lookup_error_mean", n ? sum / double(n) : 0, "eta",
          "mean |table - fast marching| / eta over " + std::to_string(n) + " pairs, " + vname);
    r.add("geodesic_lookup_error_max", worst, "eta", "largest of the same");
  }
  const double lookup_ns =
      bench::median_ms(o.runs,
                       [&] {
                         volatile float sink = 0;
                         const uint32_t n = uint32_t(big.mesh.vertex_count());
                         for (uint32_t i = 0; i < 100000; ++i)
                           sink = sink + table.distance((i * 7919u) % n, (i * 104729u) % n);
                       }) *
      1e6 / 100000.0;
  r.add("geodesic_lookup_ns", lookup_ns, "ns", "one GeodesicTable::distance() lookup");
  r.note("generated characters: BodyParams 'average', " + std::to_string(tri_vertices) + " and " +
         std::to_string(geo_vertices) + " vertices; collision pose: " +
         std::to_string(motion.frames) + " frames, arms lowered 0-86 degrees into the torso");
}

} // namespace

TACTILE_BENCH_AREA("geometry",
                   "collision frames/s on a 20k-triangle posed mesh, proximity, E_int, geodesic "
                   "precompute at 20k vertices",
                   bench_geometry);
