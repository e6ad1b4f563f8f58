// The bundled default assets (the repository's assets/ folder), built from code so that they
// can be regenerated bit for bit (`tactile make-assets --out assets`):
//
//   characters/{average,slim,bulky,child}.glb   T-pose, skinned, no animation
//   motions/<motion>.glb                        the average character + the clip
//   motions/<motion>.bvh                        the clip on the average skeleton
//   motions/<motion>.contacts.json              the contact annotation (annotation.h)
//   references/<target>/<motion>.bvh            the same motion authored on each target
//                                               (slim, bulky, child): the ground truth of the
//                                               evaluation's position error
//   README.md                                   what each file is, how to regenerate it
//
// for every motion of motion_names(), authored on the average character. The work is split
// into units ("characters/slim", "motions/clap", "README") that can be written on their own
// (tests regenerate some of them); the files of a unit do not depend on the other units.
#pragma once

#include "engine/core/progress.h"

#include <string>
#include <vector>

namespace tactile::gen {

/// Vertex count of the average source character (every motion file carries it).
constexpr int kBundleSourceVertices = 5000;
/// Vertex count of the slim, bulky and child target characters.
constexpr int kBundleTargetVertices = 10000;
/// Presets of the bundled characters, source first.
const std::vector<std::string>& bundle_presets();
/// The contact motions authored on every target as ground truth (references/<target>/M.bvh).
const std::vector<std::string>& bundle_reference_motions();

/// Every unit, in the order make-assets writes them: "characters/<preset>" for each bundled
/// preset, "motions/<motion>" for each motion, "references/<target>/<motion>" for each target
/// preset and reference motion, "README".
std::vector<std::string> bundle_units();
/// The files (relative to the bundle folder) a unit writes. Throws tactile::Error for an
/// unknown unit.
std::vector<std::string> bundle_unit_files(const std::string& unit);
/// Every file of the bundle (all units), relative to its folder.
std::vector<std::string> bundle_files();

/// Writes the given units (all of them when empty) under `dir`, creating `dir`, characters/
/// and motions/ as needed. Every file is written atomically. Throws tactile::Error naming the
/// folder or file when it cannot be written, or an unknown unit before any work.
void write_bundle(const std::string& dir, const std::vector<std::string>& units = {},
                  const ProgressFn& progress = {});

} // namespace tactile::gen
