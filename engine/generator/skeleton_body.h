// A procedural body built around a given skeleton (from a .bvh or .glb), so that mocap on that
// skeleton gets a skinned source character: the skeleton's reference pose (a BVH's first frame,
// a glTF's bind pose) is straightened into a T-pose facing +Z (spine up, legs down, arms out
// along +-X, feet forward; joints outside the humanoid map keep their local rotations), the
// body is laid out around the T-posed joints (lengths from the skeleton, girths from the
// parameters at the skeleton's height) and meshed and skinned as a procedural character.
//
// The result keeps the skeleton exactly (names, parents, bone offsets), so every clip of the
// file plays on it; its bind pose is the T-pose. Only humanoid-mapped joints carry skinning
// weights (fingers, twist and helper bones follow their parent); hands are mittens.
#pragma once

#include "engine/core/model.h"
#include "engine/generator/character.h"
#include "engine/humanoid/humanoid.h"

#include <string>
#include <vector>

namespace tactile::gen {

/// The reference pose of an asset as local transforms: a skinned file's bind pose, or for a
/// skeleton-only file (BVH) the first frame of its first clip.
std::vector<Transform> reference_pose(const Asset& asset);

/// Local transforms of `s` in a T-pose derived from `reference` (see above), the root moved
/// so that the hip joints' midpoint is at x = z = 0 (its height is left as it is).
std::vector<Transform> straighten_to_t_pose(const Skeleton& s, const std::vector<Transform>& ref,
                                            const HumanoidMap& map);

/// Builds the character (see above). `map_json` overrides the humanoid map (empty: automatic).
/// The name is the file's stem. Notes (map warnings, estimated height) go to *notes.
/// Throws tactile::Error naming the file when the skeleton cannot be mapped or the body
/// cannot be meshed, or on bad parameters or vertex counts.
Character make_character_for_skeleton(const Asset& asset, const BodyParams& params,
                                      const CharacterOptions& options,
                                      const std::string& map_json = {},
                                      BuildReport* report = nullptr,
                                      std::vector<std::string>* notes = nullptr);

} // namespace tactile::gen
