// Procedural motions authored on a given character, with their contact annotations.
//
// Contact motions (clap, hands-on-hips, hand-on-head, hands-on-knees, arms-crossed,
// hand-on-chest, long) start and end in an idle pose (arms down, clear of the body). Each
// contact's end pose is solved against the character's own mesh: the target is a vertex of the
// touched body part found by a ray, the palm is oriented against the surface normal, two-bone
// IK places the wrist, and the skinned palm vertex is driven onto the target (see author.h),
// so on the character it was authored for every annotated pair is within 4 mm and no hand
// sinks more than a few millimetres into the body. Moves ease in and out (smoothstep), holds
// are exact copies of the contact pose; 30 fps. The annotated contact frames are the holds plus
// the neighbouring ease frames where the same pairs are already within the touch distance.
//
// walk: five steps forward (+Z) from standing to standing, heel strike, foot flat, heel off,
// toe off, each stance foot pinned to the ground (leg IK), pelvis bob and sway, arm swing.
// jump: crouch, push off, ballistic flight (feet leave the ground), landing, recovery.
// Foot flags say when the heel / the ball of each foot is on the ground and still.
//
// Real characters (proportions unlike the generator's): when the first target is out of
// reach the hands go higher on the waist (hands-on-hips, up to the spine joint), meet nearer
// the chest (clap, down to 11 cm out) or the body bends further (hands-on-knees, up to 90
// degrees); a hand is its joint and every joint below it (fingers, a fist weighted to them), a
// wrist bone between forearm and hand is not body to sink into; a ray that misses the part it
// aims at (no vertex owned by it) tries its skeleton neighbours. Bundled characters never take
// these paths (their motions are the same bytes as before them).
//
// Deterministic; the character needs the canonical joints (any skeleton the humanoid mapper
// maps; rig.h aligns other bind poses and facings to the T-pose with palms down, +Y up,
// facing +Z, and undoes the turn on output).
#pragma once

#include "engine/core/model.h"
#include "engine/core/progress.h"
#include "engine/generator/annotation.h"

#include <string>
#include <vector>

namespace tactile::gen {

/// clap, hands-on-hips, hand-on-head, hands-on-knees, arms-crossed, hand-on-chest, walk,
/// jump, long (in this order).
const std::vector<std::string>& motion_names();

struct AuthoredMotion {
  Motion motion;               ///< on the character's skeleton, named after the motion
  MotionAnnotation annotation; ///< one entry per frame
};

/// Which way an aligned character (one not facing +Z in its file) faces in the motion.
enum class Facing {
  Own,     ///< its own forward, as in its file
  Standard ///< +Z, the frame retargets keep: the ground truth for sources that face +Z
};
/// Authors `name` on `character`. Throws tactile::Error listing the motions when the name is
/// unknown, or naming the problem when the character cannot perform it (unmapped skeleton, a
/// contact that cannot be placed).
AuthoredMotion make_motion(const Character& character, const std::string& name,
                           const ProgressFn& progress = {}, Facing facing = Facing::Own);

} // namespace tactile::gen
