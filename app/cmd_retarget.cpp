// tactile retarget: one source motion onto one target character, with any method.
#include "app/cli.h"
#include "app/settings_flags.h"
#include "engine/core/error.h"
#include "engine/core/files.h"
#include "engine/io/io.h"
#include "retarget/pipeline/retargeter.h"

#include <chrono>
#include <cmath>
#include <cstdio>

namespace tactile::cli {
namespace {

nlohmann::json report_json(const LoadedInputs& in, const std::string& source,
                           const std::string& target, const RetargetResult& r,
                           const Retargeter& rt) {
  nlohmann::json j;
  j["source"] = source;
  j["motion"] = in.motion_label;
  j["target"] = target;
  // The written motion's frames and rate; the solve, its figures and per_frame are at the
  // source's rate (--fps resamples the output only).
  j["frames"] = r.motion.frames;
  j["fps"] = r.motion.fps;
  j["solved_frames"] = r.poses.size();
  j["solved_fps"] = rt.source_motion().fps;
  j["settings"] = settings_to_json(r.settings);
  j["seconds"] = r.seconds;
  j["frames_per_second"] = r.frames_per_second;
  j["warnings"] = r.warnings;
  if (r.has_metrics) {
    nlohmann::json m = metrics_to_json(r.metrics);
    for (auto it = m.begin(); it != m.end(); ++it)
      j["metrics"][it.key()] = it.value();
  }
  nlohmann::json pf = nlohmann::json::array();
  for (size_t f = 0; f < r.poses.size(); ++f) {
    nlohmann::json fr;
    fr["frame"] = f;
    fr["source_contacts"] = rt.contacts().self[f].size();
    fr["target_pairs"] = rt.target_pairs()[f].size();
    fr["penetrating_triangle_pairs"] = f < r.penetrating.size() ? r.penetrating[f].size() : 0;
    pf.push_back(fr);
  }
  j["per_frame"] = pf;
  return j;
}

int run(int argc, char** argv) {
  const auto started = std::chrono::steady_clock::now();
  std::string source, motion, clip, target, out, report, reference;
  bool quiet = false;
  SettingsFlags sf;
  ArgParser p("retarget",
              "--source S [--motion M | --clip C] --target T --method METHOD --out OUT.glb|OUT.bvh "
              "[--report R.json] [weights...]",
              "Retargets a motion of the source character onto the target character, keeping\n"
              "self-contacts and foot contacts and avoiding interpenetration (methods: copy,\n"
              "copy-ik, optimize, network, network+eso, network+ik).");
  p.option("--source", "S",
           "source character (.glb/.gltf/.bvh; a mesh is needed for self-contacts)", &source)
      .option("--motion", "M", "motion file on the source's skeleton (default: a clip of S)",
              &motion)
      .option("--clip", "C", "clip name or index (in M, or in S)", &clip)
      .option("--target", "T", "target character (.glb/.gltf)", &target)
      .option("--out", "OUT", "output .glb (target + motion) or .bvh", &out)
      .option("--report", "R.json", "settings, metrics and per-frame values as JSON", &report)
      .option("--reference", "GT",
              "ground truth (the motion authored on T) for the position error; default: copy",
              &reference)
      .flag("--quiet", "no progress bar", &quiet);
  sf.declare(p, true);
  MapFlags maps;
  maps.declare(p, false);
  if (!p.parse(argc, argv)) return 0;
  if (out.empty()) throw UsageError("--out is required");
  RetargetSettings settings = sf.apply();
  std::string ext = extension_of(out);
  if (ext != ".glb" && ext != ".bvh") throw UsageError("--out must end in .glb or .bvh");
  check_writable(out);
  if (!report.empty()) check_writable(report);

  const std::string target_map = maps.target(0, 1); // a repeated --target-map before loading
  LoadedInputs in = load_inputs(source, motion, clip, target, sf.bvh_scale_checked());
  in.source.character.map_override = maps.source;
  in.target.character.map_override = target_map;
  print_warnings(in.warnings);
  Motion gt;
  RunOptions options;
  if (!reference.empty()) {
    gt = load_reference(in.target.character.skeleton, reference);
    options.reference = &gt;
  }
  ProgressBar bar("retarget", quiet);
  Retargeter rt(in.source.character, in.motion, in.target.character,
                [&](double f, const std::string& s) { return bar.update(0.2 * f, s); });
  RetargetResult r = rt.run(
      settings, [&](double f, const std::string& s) { return bar.update(0.2 + 0.8 * f, s); },
      options);
  bar.finish();
  print_warnings(r.warnings);
  write_both(
      out, [&] { save_asset(out, in.target.character, {r.motion}); },
      [&] {
        if (!report.empty())
          write_file_atomic(report, report_json(in, source, target, r, rt).dump(2) + "\n");
      });
  // The method's own time (frames/s), then the command's (loading, contacts, metrics, writing).
  const double total =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::printf("%s: %d frames, %s, %.1f frames/s (%.3g s; %.1f s in all)\n", out.c_str(),
              r.motion.frames, method_name(settings.method), r.frames_per_second, r.seconds, total);
  if (r.has_metrics) {
    // contact_error is undefined (NaN, null in the report) when no frame has a contact.
    char contact[32] = "n/a (no contact frames)";
    if (std::isfinite(r.metrics.contact_error))
      std::snprintf(contact, sizeof contact, "%.5f", r.metrics.contact_error);
    std::printf("penetration %.5f  contact_error %s  foot_accuracy %.3f  position_error %.4g  "
                "penetration_rate %.4f\n",
                r.metrics.penetration, contact, r.metrics.foot_accuracy, r.metrics.position_error,
                r.metrics.penetration_rate);
  }
  return 0;
}

} // namespace

TACTILE_COMMAND("retarget", "retarget a motion onto a target character", run);

} // namespace tactile::cli
