// tactile make-motion: a procedural motion (contacts solved against the character's own mesh)
// authored on a character, written as .glb (character + clip) or .bvh, with its contact
// annotation JSON.
#include "app/cli.h"
#include "engine/core/error.h"
#include "engine/core/files.h"
#include "engine/generator/motions.h"
#include "engine/io/io.h"

#include <algorithm>
#include <cstdio>

namespace tactile::cli {
namespace {

std::string motion_list() {
  std::string s;
  for (const auto& n : gen::motion_names())
    s += (s.empty() ? "" : ", ") + n;
  return s;
}

int run(int argc, char** argv) {
  std::string character, map, motion, out, annotation, facing = "own";
  bool quiet = false, no_annotation = false;
  ArgParser p("make-motion",
              "--character C.glb --motion NAME --out OUT.glb|OUT.bvh [--annotation OUT.json] "
              "[--facing own|standard]",
              "Authors a motion on the character C (any skeleton the humanoid mapper maps; e.g.\n"
              "from tactile make-character). A bind pose other than a T-pose facing +Z (an\n"
              "A-pose, a figure facing +X) is aligned to one first, and the motion plays\n"
              "facing the character's own forward; feet of an IK rig (under the root) follow\n"
              "the legs. Contacts are placed on C's own surface: on C, annotated vertex pairs\n"
              "are within 5 mm and at the contact poses no hand sinks deeper than 4 mm (at\n"
              "1.75 m; scaled with C's height); a move between poses that would sweep a\n"
              "hand deeper into the body is lifted out along its surface where that at least\n"
              "halves the depth. The summary's max hand depth covers every frame, with the\n"
              "frame. A contact C cannot make (out of its arm's reach, a hand that sinks into\n"
              "the body wherever it touches) is refused, saying so. 30 fps.\n"
              "Motions: " +
                  motion_list() +
                  ".\n"
                  "OUT.glb holds C with the clip; OUT.bvh the skeleton and clip. The contact\n"
                  "annotation (per frame: hand contacts with vertex pairs of C's mesh, foot\n"
                  "flags) goes to --annotation, by default next to OUT as\n"
                  "<OUT without extension>.contacts.json. Files are written atomically.");
  p.option("--character", "C.glb", "the character (.glb/.gltf, skinned)", &character)
      .option("--map", "MAP.json",
              "humanoid map override for the character {\"Hips\": \"pelvis\", ...} (see info "
              "--map)",
              &map)
      .option("--motion", "NAME", "motion name (see above)", &motion)
      .option("--out", "OUT", "output file (.glb or .bvh)", &out)
      .option("--annotation", "OUT.json", "contact annotation file (default: see above)",
              &annotation)
      .flag("--no-annotation", "do not write the annotation", &no_annotation)
      .option("--facing", "own|standard",
              "a character not facing +Z in its file: faces its own forward (own, default) or +Z "
              "(standard: the frame retargets keep, for a ground truth of sources facing +Z)",
              &facing)
      .flag("--quiet", "no progress bar", &quiet);
  if (!p.parse(argc, argv)) return 0;
  if (character.empty()) throw UsageError("--character is required");
  if (motion.empty()) throw UsageError("--motion is required (motions: " + motion_list() + ")");
  if (out.empty()) throw UsageError("--out is required");
  const auto& names = gen::motion_names();
  if (std::find(names.begin(), names.end(), motion) == names.end())
    throw UsageError("unknown motion '" + motion + "' (motions: " + motion_list() + ")");
  const std::string ext = extension_of(out);
  if (ext != ".glb" && ext != ".bvh")
    throw UsageError("--out must end in .glb or .bvh (got '" + out + "')");
  if (no_annotation && !annotation.empty())
    throw UsageError("--annotation and --no-annotation exclude each other");
  if (!no_annotation && annotation.empty())
    annotation = out.substr(0, out.size() - ext.size()) + ".contacts.json";
  if (facing != "own" && facing != "standard")
    throw UsageError("--facing takes own or standard, got '" + facing + "'");
  check_writable(out);
  if (!annotation.empty()) check_writable(annotation);

  Asset a = load_asset(character);
  a.character.map_override = map;
  if (!a.character.has_mesh())
    throw Error(character, "no mesh: make-motion places contacts on the character's surface, "
                           "so it needs a skinned character (.glb/.gltf)");
  ProgressBar bar("make-motion", quiet);
  const gen::AuthoredMotion am =
      gen::make_motion(a.character, motion, bar.callback(),
                       facing == "standard" ? gen::Facing::Standard : gen::Facing::Own);
  // The annotation is checked against the motion before anything is written.
  const gen::AnnotationCheck ch = gen::check_annotation(a.character, am.motion, am.annotation);
  if (!ch.problem.empty())
    throw Error(character, "the authored motion's contact annotation is inconsistent (" +
                               ch.problem + "); nothing written");
  // The motion, then its annotation: when either fails, neither stays.
  const std::string json = am.annotation.to_json().dump() + "\n";
  write_both(
      out, [&] { save_asset(out, a.character, {am.motion}); },
      [&] {
        if (!annotation.empty()) write_file_atomic(annotation, json);
      });
  bar.finish();
  std::printf("wrote %s: '%s' on '%s', %d frames @ %g fps (%.2f s), %d contact frames, %d "
              "pairs, max pair distance %.2f mm, max hand depth %.2f mm%s\n",
              out.c_str(), motion.c_str(), a.character.name.c_str(), am.motion.frames,
              double(am.motion.fps), double(am.motion.duration()), ch.contact_frames, ch.pairs,
              1000.0 * ch.max_pair_distance, 1000.0 * ch.max_hand_depth,
              ch.max_hand_depth > 0
                  ? (" (frame " + std::to_string(ch.worst_depth_frame) + ")").c_str()
                  : "");
  if (!annotation.empty()) std::printf("wrote %s\n", annotation.c_str());
  return 0;
}

} // namespace
} // namespace tactile::cli

TACTILE_COMMAND("make-motion", "author a contact-rich motion on a character (.glb/.bvh + JSON)",
                tactile::cli::run);
