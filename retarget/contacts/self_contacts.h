// Self-contacts in a source motion (section 3.4 of the paper): per frame, the hand groups
// against every other vertex group (and the other hand), each contact with its 3 closest
// vertex pairs, ready to be transferred to a target mesh through a vertex correspondence.
//
// What is tested, exactly (every distance scales with the character height h: the numbers are
// given at reference_height = 138 cm, the paper's shortest character, and multiplied by
// h / reference_height; so they hold in any file unit):
//  1. The mesh is posed with LBS (engine/core/kinematics.h). Vertex velocities are central
//     differences of the posed positions, (x[f+1] - x[f-1]) * fps / 2 (one-sided at the ends;
//     zero for a one-frame motion), in units per second.
//  2. Candidates: the collision BVH (engine/geometry/collision.h) returns the pairs of triangles,
//     one of a hand group and one of another group, that intersect or come closer than the
//     proximity radius (default 0.3 cm). Real files touch without intersecting (a hand resting
//     on a hip hovers a few millimetres off the skin), hence the radius. It bounds how far apart
//     two parts moving together (item 4) may be: with 1 cm, the generator's annotated motions
//     (tests/contacts/test_generated.cpp) gave false contacts of a hand gliding 5-12 mm over the
//     other forearm (arms-crossed) and of a hand at rest 1 cm off the thigh next to the hip it
//     touched (hands-on-hips); 0.3 cm (3.8 mm at 1.75 m) keeps every annotated contact (their
//     pairs are within 4 mm, the surfaces within 1-2 mm) and none of those. Groups tested against
//     each hand: every other group and the other hand, except the hand's own forearm (the two are
//     joined at the wrist and overlap whenever the wrist bends, which is not a contact) and the
//     hand itself (a fist). Triangles on the seams between groups (vertices of two groups)
//     belong to no group and are never tested.
//  3. For each candidate group pair: the gap (exact distance between the two groups' surfaces:
//     the smallest triangle-triangle distance, 0 when they intersect), the vertex gap (smallest
//     distance between a vertex of one near triangle and a vertex of the other), and the mean
//     cosine similarity of velocities: for every hand vertex of the near triangles, its nearest
//     vertex among the other group's near triangles; the similarity of the two velocities is
//     their cosine, except that two vertices both slower than rest_speed (default 5 cm/s) count
//     as 1 (at rest together) and one slow and one fast vertex count as 0 (the cosine of a
//     near-zero velocity is noise). The mean is over those hand vertices.
//  4. A candidate is a contact when the mean cosine similarity is > 0.9 (the paper) or the gap
//     is < 0.2 cm (the paper's "nearest vertices closer than 0.2 cm"). The paper measured the
//     gap between vertices of dense meshes; the meshes here have edges of 2-5 cm, where no
//     vertex pair ever comes within 0.2 cm, so the default measures the gap between surfaces
//     (an intersection then always counts as a contact). GapMeasure::Vertices restores the
//     literal vertex-to-vertex test.
//  5. Each contact keeps its pairs_per_contact (3) closest vertex pairs (hand vertex, other
//     vertex) among the vertices of the near triangles.
#pragma once

#include "engine/core/model.h"
#include "engine/core/progress.h"
#include "retarget/canon/canon_rig.h"
#include "retarget/contacts/vertex_groups.h"

#include <cstdint>
#include <memory>
#include <span>
#include <utility>
#include <vector>

namespace tactile {

class CollisionDetector;

struct SelfContactSettings {
  enum class GapMeasure { Surface, Vertices };
  float reference_height = 1.38f;    ///< height at which the distances below are given
  float touch_distance = 0.002f;     ///< contact when the gap is below this (paper: 0.2 cm)
  float proximity_distance = 0.003f; ///< candidate radius (>= touch_distance)
  float cosine_threshold = 0.9f;     ///< contact when the mean cosine similarity exceeds this
  float rest_speed = 0.05f;          ///< speed (per second) below which a vertex is at rest
  int pairs_per_contact = 3;         ///< closest vertex pairs kept per contact (>= 1)
  bool exclude_own_forearm = true;   ///< skip hand vs its own forearm (see the file comment)
  GapMeasure gap_measure = GapMeasure::Surface;
  float group_threshold = 0.5f; ///< skinning weight that puts a vertex in a group
  /// Throws tactile::Error on a non-positive or inconsistent value.
  void validate() const;
};

/// A vertex pair of a contact: `hand` is on the hand group, `other` on the other group.
struct ContactVertexPair {
  uint32_t hand = 0, other = 0;
  float distance = 0; ///< in the posed frame, file units
};

struct SelfContact {
  int hand = -1;  ///< canonical joint of the hand group (LeftHand or RightHand)
  int other = -1; ///< canonical joint of the other group (RightHand for hand-hand contacts)
  bool intersecting = false;
  float gap = 0;         ///< surface distance (0 when intersecting), file units
  float vertex_gap = 0;  ///< nearest vertex pair distance among the near triangles
  float cosine = 0;      ///< mean velocity cosine similarity (see the file comment)
  bool accepted = false; ///< passed the contact test (detect() returns accepted ones only)
  std::vector<ContactVertexPair> pairs; ///< closest first, at most pairs_per_contact
};

/// Per-character detector: vertex groups and the collision BVH are built once; detect() runs
/// per frame. Not copyable; one instance per thread.
class SelfContactDetector {
public:
  /// Throws tactile::Error when the character has no mesh ("source needs a mesh"), the rig has
  /// no canonical skinning, the character has no hand group, or the settings are invalid.
  SelfContactDetector(const Character& c, const CanonRig& rig,
                      const SelfContactSettings& settings = {});
  ~SelfContactDetector();
  SelfContactDetector(SelfContactDetector&&) noexcept;
  SelfContactDetector& operator=(SelfContactDetector&&) noexcept;

  /// Every candidate group pair of this posed frame, with its measures and decision, sorted by
  /// (hand, other). positions and velocities: one per mesh vertex.
  std::vector<SelfContact> candidates(std::span<const Vec3> positions,
                                      std::span<const Vec3> velocities);
  /// The accepted candidates only.
  std::vector<SelfContact> detect(std::span<const Vec3> positions,
                                  std::span<const Vec3> velocities);

  const VertexGroups& groups() const { return groups_; }
  const SelfContactSettings& settings() const { return settings_; }
  float scale() const { return scale_; } ///< h / reference_height
  float height() const { return height_; }

private:
  SelfContactSettings settings_;
  VertexGroups groups_;
  std::unique_ptr<CollisionDetector> detector_;
  int vertex_count_ = 0;
  float height_ = 0, scale_ = 1;
  std::vector<std::array<uint32_t, 3>> triangles_;
  std::vector<std::pair<int, int>> tested_; ///< (hand, other) group pairs the filter allows
};

/// Contacts of every frame of `m` (on the character's skeleton). progress may cancel.
/// Throws tactile::Error as SelfContactDetector does, or when m does not fit the skeleton.
std::vector<std::vector<SelfContact>> detect_self_contacts(const Character& c, const CanonRig& rig,
                                                           const Motion& m,
                                                           const SelfContactSettings& settings = {},
                                                           const ProgressFn& progress = {});

/// Vertex velocities (units per second) of the frame posed as `cur`: (next - prev) * fps / 2,
/// or the one-sided difference when `prev` or `next` is empty (first / last frame), or zero
/// when both are empty.
void vertex_velocities(std::span<const Vec3> prev, std::span<const Vec3> cur,
                       std::span<const Vec3> next, float fps, std::vector<Vec3>& out);

} // namespace tactile
