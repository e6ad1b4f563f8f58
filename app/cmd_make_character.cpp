// tactile make-character: a procedural skinned character of any body shape (engine/generator),
// written as a .glb in its T-pose; optionally built around the skeleton of a .bvh/.glb file.
#include "app/cli.h"
#include "engine/core/error.h"
#include "engine/core/files.h"
#include "engine/generator/character.h"
#include "engine/generator/skeleton_body.h"
#include "engine/io/io.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

namespace tactile::cli {
namespace {

struct ParamFlag {
  const char* flag;
  const char* help;
  float gen::BodyParams::*field;
};

const ParamFlag kParamFlags[] = {
    {"--height", "soles to head top, metres", &gen::BodyParams::height},
    {"--leg-ratio", "leg length (sole to hip joint) ratio", &gen::BodyParams::leg_ratio},
    {"--torso-ratio", "torso length (hip joint to neck base) ratio", &gen::BodyParams::torso_ratio},
    {"--arm-ratio", "arm length (shoulder to wrist) ratio", &gen::BodyParams::arm_ratio},
    {"--neck-ratio", "neck length ratio", &gen::BodyParams::neck_ratio},
    {"--neck-girth", "neck girth factor", &gen::BodyParams::neck_girth},
    {"--chest-girth", "chest girth factor", &gen::BodyParams::chest_girth},
    {"--belly-girth", "belly girth factor", &gen::BodyParams::belly_girth},
    {"--hip-girth", "hip girth factor", &gen::BodyParams::hip_girth},
    {"--upper-arm-girth", "upper arm girth factor", &gen::BodyParams::upper_arm_girth},
    {"--forearm-girth", "forearm girth factor", &gen::BodyParams::forearm_girth},
    {"--thigh-girth", "thigh girth factor", &gen::BodyParams::thigh_girth},
    {"--calf-girth", "calf girth factor", &gen::BodyParams::calf_girth},
    {"--hand-size", "hand length and width factor", &gen::BodyParams::hand_size},
    {"--head-size", "head height and width factor", &gen::BodyParams::head_size},
};

std::string preset_list() {
  std::string s;
  for (const auto& n : gen::body_preset_names())
    s += (s.empty() ? "" : "|") + n;
  return s;
}

int run(int argc, char** argv) {
  std::string preset = "average", out, skeleton, map;
  int vertices = 10000;
  bool fingers = false, quiet = false;
  constexpr int kFlags = int(sizeof kParamFlags / sizeof kParamFlags[0]);
  double values[kFlags] = {};
  ArgParser p(
      "make-character",
      "[--preset " + preset_list() +
          "] [--height H] [--leg-ratio R] [...] [--vertices N] "
          "[--fingers] [--skeleton FILE] --out OUT.glb",
      "Builds a closed, manifold, skinned humanoid in a T-pose (metres, +Y up, facing +Z,\n"
      "feet on the ground) from body-shape parameters: a preset, then any parameter flag on\n"
      "top (ratios and girths are factors, 1 = average adult). The skeleton is the canonical\n"
      "22 joints (plus 15 finger joints per hand with --fingers).\n"
      "--skeleton FILE builds the body around the mapped skeleton of a .bvh/.glb/.gltf\n"
      "instead (its first frame, or bind pose, straightened into a T-pose; lengths from the\n"
      "skeleton, girths from the parameters at the skeleton's height; --height is ignored):\n"
      "the result plays FILE's clips and any clip on the same skeleton, e.g.\n"
      "  tactile make-character --skeleton clip.bvh --out actor.glb\n"
      "  tactile retarget --source actor.glb --motion clip.bvh ...\n"
      "The output is written atomically: on any error no file is left at OUT.");
  p.option("--preset", "NAME", "body preset: " + preset_list() + " (default average)", &preset);
  for (int k = 0; k < kFlags; ++k)
    p.option(kParamFlags[k].flag, "X", kParamFlags[k].help, &values[k]);
  p.option("--vertices", "N", "exact vertex count, 3000 to 50000 recommended (default 10000)",
           &vertices)
      .flag("--fingers", "15 finger joints per hand instead of mitten hands", &fingers)
      .option("--skeleton", "FILE", "build around the skeleton of a .bvh/.glb/.gltf", &skeleton)
      .option("--map", "MAP.json", "humanoid map override for --skeleton", &map)
      .option("--out", "OUT.glb", "output file (.glb)", &out)
      .flag("--quiet", "no progress bar", &quiet);
  if (!p.parse(argc, argv)) return 0;
  if (out.empty()) throw UsageError("--out is required");
  if (extension_of(out) != ".glb")
    throw UsageError("--out must be a .glb file (got '" + out + "')");
  if (!map.empty() && skeleton.empty()) throw UsageError("--map needs --skeleton");
  if (fingers && !skeleton.empty())
    throw UsageError("--fingers cannot be used with --skeleton (the skeleton's own joints are "
                     "kept; hands are mittens)");

  // Bad parameter values are command-line mistakes: usage errors (exit 2).
  gen::BodyParams params;
  try {
    params = gen::body_preset(preset); // throws listing the presets
    bool custom = false;
    for (int k = 0; k < kFlags; ++k)
      if (p.given(kParamFlags[k].flag)) {
        if (!std::isfinite(values[k]))
          throw UsageError(std::string(kParamFlags[k].flag) + " must be a finite number");
        params.*kParamFlags[k].field = float(values[k]);
        custom = true;
      }
    if (custom) params.name = "custom";
    params.validate();
    gen::check_vertex_count(vertices);
  } catch (const Error& e) {
    throw UsageError(e.what());
  }
  check_writable(out);

  gen::CharacterOptions opt;
  opt.vertices = vertices;
  opt.fingers = fingers;
  ProgressBar bar("make-character", quiet);
  opt.progress = bar.callback();
  gen::BuildReport report;
  Character c;
  std::vector<std::string> notes;
  if (skeleton.empty()) {
    c = gen::make_character(params, opt, &report);
  } else {
    const Asset a = load_asset(skeleton);
    c = gen::make_character_for_skeleton(a, params, opt, map, &report, &notes);
  }
  // A body of its own parameters is named after its file (what `tactile info` and the viewer
  // then call it), not "custom".
  if (params.name == "custom") c.name = std::filesystem::path(out).stem().string();
  save_glb(out, c, {});
  bar.finish();
  for (const auto& n : notes)
    std::fprintf(stderr, "tactile make-character: note: %s\n", n.c_str());
  std::printf("wrote %s: '%s', %d joints, %d vertices, %d triangles, height %.3f m, %s\n",
              out.c_str(), c.name.c_str(), c.skeleton.size(), c.mesh.vertex_count(),
              c.mesh.triangle_count(), double(report.height), report.topology.summary().c_str());
  return 0;
}

} // namespace
} // namespace tactile::cli

TACTILE_COMMAND("make-character", "build a procedural skinned character (presets, body shape)",
                tactile::cli::run);
