// tactile metrics: the evaluation metrics (retarget/metrics/metrics.h) of a retargeted motion
// given as files.
#include "app/cli.h"
#include "app/settings_flags.h"
#include "engine/core/error.h"
#include "engine/core/files.h"
#include "engine/humanoid/humanoid.h"
#include "engine/io/io.h"
#include "retarget/canon/canon_rig.h"
#include "retarget/canon/scale_animation.h"
#include "retarget/contacts/bind_motion.h"
#include "retarget/metrics/metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace tactile::cli {
namespace {

int run(int argc, char** argv) {
  std::string source, motion, clip, target, result, result_clip, json_out, geodesic = "on";
  std::string reference;
  double sigma = 0.5;
  bool quiet = false;
  ArgParser p("metrics",
              "--source S [--motion M | --clip C] --target T --result R.glb|R.bvh [--json OUT]",
              "Evaluates a retargeted motion: interpenetration (Eq. 4 on height-normalised\n"
              "vertices), vertex-contact error (source self-contacts transferred to the target),\n"
              "foot-contact accuracy, global position error (NKN, against --reference when given,\n"
              "else against the copy motion) and\n"
              "the limb penetration rate. R holds the retargeted motion on T's skeleton (same\n"
              "joint names; a .glb from `tactile retarget` or a .bvh); the source motion comes\n"
              "from --motion (on S's skeleton) or --clip of S. The penetration is split by\n"
              "the pair of parts whose triangles collide (the 3 largest printed, every one in\n"
              "the JSON's penetration_by_parts).");
  p.option("--source", "S", "source character (.glb/.gltf/.bvh; self-contacts need a mesh)",
           &source)
      .option("--motion", "M", "source motion file on the source's skeleton", &motion)
      .option("--clip", "C", "clip name or index (of M, or of S without --motion)", &clip)
      .option("--target", "T", "target character (.glb/.gltf with a mesh)", &target)
      .option("--result", "R", "retargeted motion on T's skeleton (.glb/.gltf/.bvh)", &result)
      .option("--result-clip", "C", "clip of R (default: the first)", &result_clip)
      .option("--reference", "GT", "ground truth: the motion authored on T (position error)",
              &reference)
      .option("--json", "OUT", "write the metrics and per-frame arrays as JSON", &json_out)
      .option("--sigma", "S", "cone distance field parameter (height-normalised, default 0.5)",
              &sigma)
      .option("--geodesic", "on|off", "geodesic pair weights of Eq. 5 (default on)", &geodesic)
      .flag("--quiet", "no progress bar", &quiet);
  MapFlags maps;
  maps.declare(p, false);
  double bvh_scale_flag = 0;
  declare_bvh_scale(p, &bvh_scale_flag);
  if (!p.parse(argc, argv)) return 0;
  const float bvh_scale = checked_bvh_scale(bvh_scale_flag);
  if (source.empty()) throw UsageError("--source is required");
  if (target.empty()) throw UsageError("--target is required");
  if (result.empty()) throw UsageError("--result is required");
  if (!(sigma > 0) || !std::isfinite(sigma)) throw UsageError("--sigma must be > 0");
  if (geodesic != "on" && geodesic != "off") throw UsageError("--geodesic must be on or off");
  if (!json_out.empty()) check_writable(json_out);

  std::vector<std::string> warnings;
  Asset src = load_asset_noting(source, warnings, bvh_scale);
  src.character.source_path = source;
  if (!src.character.has_mesh())
    warnings.push_back(source +
                       ": source has no mesh: no self-contacts, so contact_error is n/a "
                       "(skin its skeleton with `tactile make-character --skeleton " +
                       source + "`)");
  Motion sm;
  if (!motion.empty()) {
    Asset ma = load_asset_noting(motion, warnings, bvh_scale);
    sm = bind_motion(src.character.skeleton, ma.character.skeleton, select_clip(ma, clip), motion);
  } else {
    if (src.clips.empty()) throw Error(source, "has no animation: give the motion with --motion M");
    sm = select_clip(src, clip);
  }
  sm = read_without_collapsed_scales(src.character.skeleton, sm, motion.empty() ? source : motion,
                                     warnings);
  Asset tgt = load_asset_noting(target, warnings, bvh_scale);
  print_warnings(warnings);
  tgt.character.source_path = target;
  if (!tgt.character.has_mesh()) throw Error(target, "target needs a mesh");
  src.character.require_usable_mesh();
  tgt.character.require_usable_mesh();
  Asset res = load_asset(result);
  if (res.clips.empty()) throw Error(result, "holds no motion");
  Motion rm = bind_motion(tgt.character.skeleton, res.character.skeleton,
                          select_clip(res, result_clip), result);

  Motion gt;
  if (!reference.empty()) gt = load_reference(tgt.character.skeleton, reference);

  MetricsSettings ms;
  ms.sigma = sigma;
  ms.geodesic = geodesic == "on";
  ProgressBar bar("metrics", quiet);
  const HumanoidMap smap = map_humanoid_of(src.character.skeleton, source, maps.source);
  const HumanoidMap tmap = map_humanoid_of(tgt.character.skeleton, target, maps.target(0, 1));
  const CanonRig srig = build_source_rig(src.character, smap, sm);
  const CanonRig trig = build_canon_rig(tgt.character, tmap);
  MetricsCase in;
  in.source = &src.character;
  in.source_rig = &srig;
  in.source_motion = &sm;
  in.target = &tgt.character;
  in.target_rig = &trig;
  in.result = &rm;
  in.reference = reference.empty() ? nullptr : &gt;
  Metrics m = compute_metrics(in, ms, bar.callback());
  bar.finish();
  print_warnings(m.contact_notes);

  auto num = [](double v) {
    char b[32];
    if (std::isnan(v)) return std::string("- (no contact frames)");
    std::snprintf(b, sizeof b, "%.6g", v);
    return std::string(b);
  };
  std::printf("frames            %d (%d with source self-contacts)\n", m.frames, m.contact_frames);
  std::printf("penetration       %s\n", num(m.penetration).c_str());
  // Where it comes from: the largest part pairs (all in the JSON).
  for (size_t i = 0; i < std::min<size_t>(3, m.penetration_by_parts.size()); ++i) {
    const PartPairPenetration& p = m.penetration_by_parts[i];
    std::printf(
        "  %-28s %.6g (%.0f %%)\n",
        (std::string(penetration_part_name(p.a)) + "-" + penetration_part_name(p.b)).c_str(),
        p.penetration, m.penetration > 0 ? 100.0 * p.penetration / m.penetration : 0.0);
  }
  std::printf("contact_error     %s\n", num(m.contact_error).c_str());
  std::printf("foot_accuracy     %s\n", num(m.foot_accuracy).c_str());
  std::printf("position_error    %s (against %s)\n", num(m.position_error).c_str(),
              m.position_from_reference ? "the reference" : "copy");
  std::printf("penetration_rate  %s\n", num(m.penetration_rate).c_str());
  if (!json_out.empty()) {
    auto j = metrics_to_json(m);
    j["source"] = source;
    j["motion"] = motion.empty() ? source : motion;
    j["target"] = target;
    j["result"] = result;
    if (!reference.empty()) j["reference"] = reference;
    write_file_atomic(json_out, j.dump(1));
    std::printf("wrote %s\n", json_out.c_str());
  }
  return 0;
}

} // namespace
} // namespace tactile::cli

TACTILE_COMMAND("metrics", "evaluate a retargeted motion (penetration, contacts, feet, positions)",
                tactile::cli::run);
