// `tactile bench contacts`: self-contact detection over a 1000-frame clip (frames/s, posing
// included), foot contacts, vertex groups, the vertex correspondence at 20k x 20k vertices, and
// the evaluation metrics per frame. (Collision, proximity, E_int and geodesics alone are in
// `tactile bench geometry`.)
//
// Inputs: a generated character (engine/generator, 10002 vertices) with a procedural 1000-frame
// clip in which both hands swing down onto the thighs and hips and back up every 100 frames, so
// that about half of the frames hold hand-body contacts; with the shared data, the shared
// mannequin (gdquest_mannequiny, 10366 vertices) over its clips looped to 1000 frames (few
// contacts: the cost of detection on a clean clip). The correspondence maps a 20000-vertex
// generated "average" character onto a 20000-vertex "bulky" one.
//
// Wall-clock medians over the runs (at most 3 passes of the 1000-frame clips); the CPU time (all
// threads) is given beside them because the machine may be shared.
#include "app/bench.h"
#include "engine/core/error.h"
#include "engine/core/kinematics.h"
#include "engine/generator/character.h"
#include "engine/humanoid/humanoid.h"
#include "engine/io/io.h"
#include "retarget/canon/canon_rig.h"
#include "retarget/contacts/contact_analysis.h"
#include "retarget/contacts/correspondence.h"
#include "retarget/metrics/metrics.h"

#include <cmath>
#include <filesystem>
#include <optional>

namespace {

using namespace tactile;
namespace fs = std::filesystem;

/// Both arms swing from the T-pose down to the sides of the body and back, period 100 frames,
/// forearms slightly bent inwards, so the hands brush the hips and thighs at the bottom.
Motion hands_to_thighs(const Skeleton& s, int frames) {
  Motion m = Motion::rest_pose(s, frames, 30);
  const int la = s.find("LeftArm"), ra = s.find("RightArm"), lf = s.find("LeftForeArm"),
            rf = s.find("RightForeArm");
  if (la < 0 || ra < 0 || lf < 0 || rf < 0)
    throw Error("bench contacts: generated skeleton lacks the arm joints");
  for (int f = 0; f < frames; ++f) {
    const float u = 0.5f - 0.5f * std::cos(2.0f * float(M_PI) * float(f) / 100.0f);
    const float a = 1.45f * u, b = 0.25f * u;
    auto turn = [&](int j, float angle, const Vec3& axis) {
      m.rotation(f, j) = s.rest[j].rotation * Quat(Eigen::AngleAxisf(angle, axis));
    };
    turn(la, -a, Vec3::UnitZ());
    turn(ra, a, Vec3::UnitZ());
    turn(lf, -b, Vec3::UnitZ());
    turn(rf, b, Vec3::UnitZ());
  }
  return m;
}

/// Clips of an asset concatenated and looped to `frames` frames (same skeleton, first clip's fps).
Motion looped(const Asset& a, int frames) {
  Motion m = Motion::rest_pose(a.character.skeleton, frames, a.clips.front().fps);
  int f = 0, usable = 0;
  for (const Motion& c : a.clips)
    usable += c.fps == m.fps ? c.frames : 0;
  if (usable == 0) throw Error(a.character.source_path, "no clip to loop");
  while (f < frames)
    for (const Motion& c : a.clips) {
      if (c.fps != m.fps) continue;
      for (int k = 0; k < c.frames && f < frames; ++k, ++f)
        for (int j = 0; j < m.joints; ++j) {
          m.rotation(f, j) = c.rotation(k, j);
          m.translation(f, j) = c.translation(k, j);
        }
    }
  return m;
}

struct Timed {
  double wall_ms = 0, cpu_ms = 0;
};
template <class F> Timed time_runs(int runs, F&& f) {
  std::vector<double> w, c;
  for (int r = 0; r < std::max(1, runs); ++r) {
    const double c0 = bench::process_cpu_ms(), w0 = bench::wall_ms();
    f();
    w.push_back(bench::wall_ms() - w0);
    c.push_back(bench::process_cpu_ms() - c0);
  }
  return {bench::median(w), bench::median(c)};
}

void detection(const std::string& key, const std::string& what, const Character& c, const Motion& m,
               int runs, bench::Report& r) {
  const CanonRig rig = build_source_rig(c, map_humanoid(c.skeleton), m);
  std::vector<std::vector<SelfContact>> out;
  const Timed t = time_runs(runs, [&] { out = detect_self_contacts(c, rig, m); });
  int frames_with = 0;
  for (const auto& f : out)
    frames_with += f.empty() ? 0 : 1;
  const std::string d = what + ", " + std::to_string(c.mesh.vertex_count()) + " vertices, " +
                        std::to_string(m.frames) + " frames";
  r.add("self_contacts_fps" + key, t.wall_ms > 0 ? 1000.0 * m.frames / t.wall_ms : 0, "fps",
        "self-contact detection incl. LBS posing, " + d);
  r.add("self_contacts_cpu_ms_per_frame" + key, t.cpu_ms / m.frames, "ms",
        "CPU time per frame, all threads (same)");
  r.add("self_contact_frames" + key, frames_with, "frames", "frames with a contact (same)");
  const Timed ft =
      time_runs(runs, [&] { detect_foot_contacts(c.skeleton, rig, m, FootContactSettings{}); });
  r.add("foot_contacts_ms" + key, ft.wall_ms, "ms", "foot contacts (FK + thresholds + fill), " + d);
}

void bench_contacts(const bench::Options& o, bench::Report& r) {
  const int runs = std::min(3, std::max(1, o.runs));
  const int frames = o.quick ? 100 : 1000;
  gen::CharacterOptions co;
  co.vertices = o.quick ? 1502 : 10002;
  const Character body = gen::make_character(gen::BodyParams{}, co);
  const Motion swing = hands_to_thighs(body.skeleton, frames);
  detection("", "generated character, hands swung onto the thighs", body, swing, runs, r);

  {
    const CanonRig rig = build_canon_rig(body, map_humanoid(body.skeleton));
    const double ms =
        bench::median_ms(o.runs, [&] { build_vertex_groups(rig, body.mesh.triangles); });
    r.add("vertex_groups_ms", ms, "ms",
          "vertex groups, " + std::to_string(body.mesh.vertex_count()) + " vertices");
  }

  const fs::path mannequin =
      fs::path(o.data) / "characters/gdquest_mannequiny/mannequiny-0.3.0.glb";
  std::error_code ec;
  if (fs::exists(mannequin, ec)) {
    const Asset a = load_asset(mannequin.string());
    detection("_mannequin", "shared mannequin, its clips looped", a.character, looped(a, frames),
              runs, r);
  } else {
    r.note("shared mannequin absent (" + mannequin.string() + "): its figures are skipped");
  }

  // Correspondence at 20k x 20k.
  {
    gen::CharacterOptions c20;
    c20.vertices = o.quick ? 3000 : 20000;
    const Character src = gen::make_character(gen::body_preset("average"), c20);
    const Character dst = gen::make_character(gen::body_preset("bulky"), c20);
    const CanonRig rs = build_canon_rig(src, map_humanoid(src.skeleton));
    const CanonRig rd = build_canon_rig(dst, map_humanoid(dst.skeleton));
    const std::string d = std::to_string(src.mesh.vertex_count()) + " -> " +
                          std::to_string(dst.mesh.vertex_count()) + " vertices (average -> bulky)";
    std::optional<CorrespondenceIndex> index;
    const Timed build = time_runs(runs, [&] { index.emplace(rd); });
    const Timed map = time_runs(runs, [&] { index->map(rs); });
    r.add("correspondence_index_ms", build.wall_ms, "ms",
          "target features + k-d tree, " + std::to_string(dst.mesh.vertex_count()) + " vertices");
    r.add("correspondence_map_ms", map.wall_ms, "ms", "features + nearest neighbours, " + d);
    r.add("correspondence_map_cpu_ms", map.cpu_ms, "ms", "CPU time, all threads (same)");
    r.add("correspondence_total_ms", build.wall_ms + map.wall_ms, "ms", "index + map, " + d);
  }

  // Metrics per frame: the copy of the swing clip on a bulky character.
  {
    gen::CharacterOptions cm;
    cm.vertices = o.quick ? 1502 : 10002;
    const Character target = gen::make_character(gen::body_preset("bulky"), cm);
    const int mf = o.quick ? 20 : 100;
    Motion clip = swing;
    clip.frames = mf;
    clip.rotations.resize(size_t(mf) * clip.joints);
    clip.translations.resize(size_t(mf) * clip.joints);
    const CanonRig rs = build_source_rig(body, map_humanoid(body.skeleton), clip);
    const CanonRig rt = build_canon_rig(target, map_humanoid(target.skeleton));
    const Motion result = motion_from_canon(
        target.skeleton, rt,
        copy_canon_poses(rs, rt, canon_poses_from_motion(body.skeleton, rs, clip)), clip.fps,
        "copy");
    const ContactAnalysis contacts = analyze_contacts(body, rs, clip);
    const auto corr = compute_correspondence(rs, rt);
    MetricsCase in;
    in.source = &body;
    in.source_rig = &rs;
    in.source_motion = &clip;
    in.target = &target;
    in.target_rig = &rt;
    in.result = &result;
    in.contacts = &contacts;
    in.correspondence = &corr;
    const Timed t = time_runs(runs, [&] { compute_metrics(in); });
    r.add("metrics_ms_per_frame", t.wall_ms / mf, "ms",
          "all five metrics (geodesic table included), copy of the swing clip on a " +
              std::to_string(target.mesh.vertex_count()) + "-vertex bulky character, " +
              std::to_string(mf) + " frames");
    r.add("metrics_cpu_ms_per_frame", t.cpu_ms / mf, "ms", "CPU time per frame (same)");
  }
}

} // namespace

TACTILE_BENCH_AREA("contacts", "self-contact and foot-contact detection, correspondence, metrics",
                   bench_contacts);
