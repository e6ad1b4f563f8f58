// tactile contacts: the self-contacts and foot contacts of a source motion (section 3.4), and
// with a target their transfer through the vertex correspondence and which of them the
// retargeter enforces (retarget/contacts/reach_gate.h).
#include "app/cli.h"
#include "app/settings_flags.h"
#include "engine/core/error.h"
#include "engine/core/files.h"
#include "engine/humanoid/humanoid.h"
#include "engine/io/io.h"
#include "retarget/canon/canon_rig.h"
#include "retarget/canon/scale_animation.h"
#include "retarget/contacts/bind_motion.h"
#include "retarget/contacts/contact_analysis.h"
#include "retarget/contacts/correspondence.h"
#include "retarget/contacts/reach_gate.h"

#include <cstdio>
#include <map>
#include <optional>

namespace tactile::cli {
namespace {

// "10-45, 60, 62-80" from per-frame flags.
std::string frame_runs(const std::vector<int>& frames) {
  std::string out;
  for (size_t i = 0; i < frames.size();) {
    size_t j = i;
    while (j + 1 < frames.size() && frames[j + 1] == frames[j] + 1)
      ++j;
    if (!out.empty()) out.append(", ");
    out.append(std::to_string(frames[i]));
    if (j > i) out.append("-").append(std::to_string(frames[j]));
    i = j + 1;
  }
  return out;
}

int run(int argc, char** argv) {
  std::string source, motion, clip, target, json_out, gap = "surface";
  bool quiet = false, brief = false;
  ArgParser p("contacts", "--source S [--motion M | --clip C] [--target T] [--json OUT]",
              "Detects the self-contacts of a source motion (hand groups against every other\n"
              "vertex group, by BVH intersection and proximity, with the velocity test of the\n"
              "paper) and the foot contacts (heels and toes), and prints a per-frame summary.\n"
              "S gives the mesh (a BVH has none: only its foot contacts are reported; skin its\n"
              "skeleton with `tactile make-character --skeleton` for self-contacts). --motion is\n"
              "a BVH or glTF clip on S's skeleton (same joint names); without it --clip picks a\n"
              "clip of S. With --target the contact vertex pairs are transferred to T's mesh\n"
              "through the vertex correspondence. --json writes everything (per frame: contacts\n"
              "with parts and vertex pairs, transferred pairs, foot flags).");
  p.option("--source", "S", "source character (.glb/.gltf with a skinned mesh; a .bvh: feet only)",
           &source)
      .option("--motion", "M", "motion file on the source's skeleton (.bvh/.glb/.gltf)", &motion)
      .option("--clip", "C", "clip name or index (of M, or of S without --motion)", &clip)
      .option("--target", "T", "target character: transfer the contact pairs to its mesh", &target)
      .option("--json", "OUT", "write the full result as JSON", &json_out)
      .option("--gap", "surface|vertices",
              "how the 0.2 cm touch test measures the gap (default surface)", &gap)
      .flag("--brief", "no per-frame lines, only the summary", &brief)
      .flag("--quiet", "no progress bar", &quiet);
  MapFlags maps;
  maps.declare(p, false);
  double bvh_scale_flag = 0;
  declare_bvh_scale(p, &bvh_scale_flag);
  if (!p.parse(argc, argv)) return 0;
  const float bvh_scale = checked_bvh_scale(bvh_scale_flag);
  if (source.empty()) throw UsageError("--source is required");
  ContactSettings settings;
  if (gap == "surface")
    settings.self.gap_measure = SelfContactSettings::GapMeasure::Surface;
  else if (gap == "vertices")
    settings.self.gap_measure = SelfContactSettings::GapMeasure::Vertices;
  else
    throw UsageError("--gap must be surface or vertices");
  if (!json_out.empty()) check_writable(json_out);

  std::vector<std::string> warnings;
  Asset src = load_asset_noting(source, warnings, bvh_scale);
  src.character.require_usable_mesh();
  // A skeleton-only source (a BVH) has foot contacts but no surface for self-contacts.
  const bool has_mesh = src.character.has_mesh();
  const std::string skin_it =
      "skin its skeleton with `tactile make-character --skeleton " + source + "`";
  if (!has_mesh && !target.empty())
    throw Error(source, "source needs a mesh for self-contacts to transfer to --target (a BVH has "
                        "none: " +
                            skin_it + ")");
  src.character.source_path = source;
  Motion m;
  std::string label;
  if (!motion.empty()) {
    Asset ma = load_asset_noting(motion, warnings, bvh_scale);
    const Motion& c = select_clip(ma, clip);
    m = bind_motion(src.character.skeleton, ma.character.skeleton, c, motion);
    label = motion + (c.name.empty() ? "" : " [" + c.name + "]");
  } else {
    if (src.clips.empty()) throw Error(source, "has no animation: give the motion with --motion M");
    m = select_clip(src, clip);
    label = source + " [" + m.name + "]";
  }
  if (!has_mesh)
    warnings.push_back(source +
                       ": source has no mesh: foot contacts only (self-contacts need "
                       "one: " +
                       skin_it + ")");
  m = read_without_collapsed_scales(src.character.skeleton, m, motion.empty() ? source : motion,
                                    warnings);
  std::optional<Asset> tgt;
  if (!target.empty()) tgt = load_asset_noting(target, warnings, bvh_scale);
  print_warnings(warnings); // before the target's checks: a skipped mesh is explained first
  if (tgt) {
    if (!tgt->character.has_mesh()) throw Error(target, "target needs a mesh");
    tgt->character.require_usable_mesh();
    tgt->character.source_path = target;
  }

  ProgressBar bar("contacts", quiet);
  auto progress = [&](double lo, double hi) -> ProgressFn {
    return [&bar, lo, hi](double f, const std::string& s) {
      return bar.update(lo + (hi - lo) * f, s);
    };
  };
  const HumanoidMap smap = map_humanoid_of(src.character.skeleton, source, maps.source);
  const CanonRig srig = build_source_rig(src.character, smap, m);
  const double split = tgt ? 0.85 : 1.0;
  ContactAnalysis a = has_mesh
                          ? analyze_contacts(src.character, srig, m, settings, progress(0, split))
                          : analyze_foot_contacts(src.character, srig, m, settings);
  std::vector<uint32_t> corr;
  std::optional<ReachGateResult> gate;
  std::vector<std::string> reach; // the warnings about contacts out of reach
  if (tgt) {
    const HumanoidMap tmap = map_humanoid_of(tgt->character.skeleton, target, maps.target(0, 1));
    const CanonRig trig = build_canon_rig(tgt->character, tmap);
    corr = compute_correspondence(srig, trig, {}, progress(split, 1.0));
    const auto sposes = canon_poses_from_motion(src.character.skeleton, srig, m);
    const auto copy = copy_canon_poses(srig, trig, sposes);
    gate = reachable_target_pairs(a, corr, trig, copy, {}, {&srig, &sposes});
    reach = describe_reach_gate(*gate, target, trig.height);
  }
  bar.finish();
  print_warnings(reach);

  // Summary.
  if (has_mesh)
    std::printf("source  %s: %d vertices, %d triangles, height %.3f\n", source.c_str(),
                src.character.mesh.vertex_count(), src.character.mesh.triangle_count(), a.height);
  else
    std::printf("source  %s: skeleton only (no mesh), height %.3f\n", source.c_str(), a.height);
  std::printf("motion  %s: %d frames at %g fps\n", label.c_str(), a.frames(), a.fps);
  if (has_mesh) {
    VertexGroups g = build_vertex_groups(srig, src.character.mesh.triangles);
    std::printf("groups ");
    for (int k = 0; k < kCanonCount; ++k)
      if (!g.vertices[k].empty()) std::printf(" %s:%zu", kCanonName[k], g.vertices[k].size());
    std::printf("\n");
  }
  const float scale = a.height / settings.self.reference_height;
  if (has_mesh) {
    std::printf("tests   touch < %.4g, proximity < %.4g (file units), cosine > %.2f, gap "
                "measured between %s\n",
                settings.self.touch_distance * scale, settings.self.proximity_distance * scale,
                settings.self.cosine_threshold, gap == "surface" ? "surfaces" : "vertices");
    std::printf("self-contacts in %d of %d frames\n", a.frames_with_contacts(), a.frames());
  } else {
    std::printf("self-contacts not detected (no mesh)\n");
  }
  std::map<std::string, std::vector<int>> by_part;
  for (int f = 0; f < a.frames(); ++f)
    for (const auto& c : a.self[f])
      by_part[contact_name(c)].push_back(f);
  for (const auto& [name, frames] : by_part)
    std::printf("  %-24s %4zu frames: %s\n", name.c_str(), frames.size(),
                frame_runs(frames).c_str());
  std::printf("foot contacts (share of frames):");
  for (int j = 0; j < kFootJoints; ++j) {
    int on = 0;
    for (int f = 0; f < a.feet.frames(); ++f)
      on += a.feet.flags[f][j];
    std::printf(" %s %.0f%%", foot_joint_name(j),
                a.feet.frames() ? 100.0 * on / a.feet.frames() : 0.0);
  }
  std::printf("\n");
  if (tgt)
    std::printf("target  %s: %d vertices (pairs transferred by feature correspondence)\n",
                target.c_str(), tgt->character.mesh.vertex_count());
  if (!brief)
    for (int f = 0; f < a.frames(); ++f) {
      if (a.self[f].empty()) continue;
      std::printf("frame %d:", f);
      for (size_t k = 0; k < a.self[f].size(); ++k) {
        const SelfContact& c = a.self[f][k];
        std::printf("  %s%s gap %.4g pairs", contact_name(c).c_str(),
                    c.intersecting ? " (intersecting)" : "", c.gap);
        for (const auto& pr : c.pairs)
          std::printf(" %u-%u", pr.hand, pr.other);
        if (tgt) {
          std::printf(" -> target");
          for (const auto& t : gate->contact_pairs[f][k])
            std::printf(" %u-%u", t.a, t.b);
          std::printf(" (%s%.1f %% of its height apart in the copy pose%s)",
                      gate->was_slid[f][k] ? "slid to the nearest point of the part: " : "",
                      100.0 * gate->gap_share[f][k], gate->enforced[f][k] ? "" : ": not enforced");
        }
      }
      std::printf("\n");
    }

  if (!json_out.empty()) {
    auto j = contacts_to_json(a, source, label, tgt ? &corr : nullptr, target,
                              tgt ? tgt->character.mesh.vertex_count() : 0);
    if (gate)
      for (int f = 0; f < a.frames(); ++f)
        for (size_t k = 0; k < a.self[f].size(); ++k) {
          auto& jc = j["per_frame"][size_t(f)]["contacts"][k];
          jc["copy_gap_share"] = gate->gap_share[f][k];
          jc["enforced"] = bool(gate->enforced[f][k]);
          jc["slid"] = bool(gate->was_slid[f][k]);
          if (gate->was_slid[f][k]) {
            // target_pairs: what retargeting enforces and the metric measures.
            jc["correspondence_pairs"] = jc["target_pairs"];
            nlohmann::json tp = nlohmann::json::array();
            for (const auto& t : gate->contact_pairs[f][k])
              tp.push_back({t.a, t.b});
            jc["target_pairs"] = tp;
          }
        }
    write_file_atomic(json_out, j.dump(1));
    std::printf("wrote %s\n", json_out.c_str());
  }
  return 0;
}

} // namespace
} // namespace tactile::cli

TACTILE_COMMAND("contacts",
                "detect self-contacts and foot contacts of a motion (and transfer them)",
                tactile::cli::run);
