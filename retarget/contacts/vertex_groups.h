// Vertex groups of section 3.4: per canonical joint, the vertices whose skinning weight to that
// joint is at least 0.5, and the triangles formed by those vertices.
//
// The weight of a vertex to canonical joint c is the sum of its skinning weights to every
// skeleton joint k whose canonical owner is c (CanonRig::owner: k itself when mapped, else its
// nearest mapped ancestor). So the hand group takes the hand joint, its finger joints and any
// other unmapped descendant of the hand (KayKit's second hand joint, Monk's mitten fingers and
// thumbs), and twist bones count for the canonical joint that owns them. Weights to joints
// without an owner (scene roots above the hips) belong to no group. Rigid meshes parented to a
// joint (Monk's head) are skinned with weight 1 by the glTF reader, so they form groups too.
//
// A vertex belongs to at most one group: the canonical joint of largest summed weight, when
// that weight is >= threshold (with the paper's 0.5, only an exact 0.5/0.5 split has two
// candidates; the lower canonical index wins). A triangle belongs to a group when its three
// vertices do; other triangles (the seams between parts) belong to none.
#pragma once

#include "engine/humanoid/humanoid.h"
#include "retarget/canon/canon_rig.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace tactile {

/// Summed skinning weight of each vertex to each canonical joint (see the file comment);
/// rows sum to 1 minus the weight to unowned joints.
std::vector<std::array<float, kCanonCount>> canonical_weights(const CanonRig& rig);

struct VertexGroups {
  std::vector<int> vertex_group;   ///< per vertex: canonical joint index, or -1
  std::vector<int> triangle_group; ///< per triangle: canonical joint index, or -1
  std::array<std::vector<uint32_t>, kCanonCount> vertices;  ///< per group, increasing
  std::array<std::vector<uint32_t>, kCanonCount> triangles; ///< per group, increasing

  bool has(int group) const { return !triangles[group].empty(); }
};

/// Groups of the rig's character (CanonRig's canonical skinning must be present, i.e. the
/// character had a mesh). `triangles` is the character's triangle list. Throws tactile::Error
/// when the rig has no skinning, a triangle index is out of range, or threshold is not in (0, 1].
VertexGroups build_vertex_groups(const CanonRig& rig,
                                 const std::vector<std::array<uint32_t, 3>>& triangles,
                                 float threshold = 0.5f);

/// "LeftHand" etc. for a group index, "none" for -1.
std::string group_name(int group);

/// True for the two hand groups.
inline bool is_hand_group(int g) {
  return g == ci(Canon::LeftHand) || g == ci(Canon::RightHand);
}

/// Bones between canonical joints a and b on the rig's canonical tree, absent joints contracted
/// onto their nearest present ancestor (an absent joint counts as that ancestor). Used by the
/// penetration pair rule (retarget/metrics/penetration_pairs.h); the optimiser's rule too.
std::array<std::array<int, kCanonCount>, kCanonCount> canonical_bone_hops(const CanonRig& rig);

/// Dominant canonical owner per triangle: the canonical joint with the largest summed canonical
/// weight (canonical_weights) over its three vertices, or -1 when it has none (static). The rig
/// needs canonical skinning of the triangles' mesh (throws tactile::Error otherwise or on an index
/// out of range).
std::vector<int> dominant_triangle_owners(const CanonRig& rig,
                                          const std::vector<std::array<uint32_t, 3>>& triangles);

} // namespace tactile
