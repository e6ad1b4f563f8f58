// The limb penetration rate (after STaR, Yang et al. 2025: the share of limb vertices that are
// inside the body), a simpler second penetration figure beside the cone-field E_int.
//
// Definition used here, per posed frame of a character:
//  - limb vertices: the vertex groups (vertex_groups.h) of Arm, ForeArm, Hand, UpLeg, Leg, Foot
//    and ToeBase, both sides; body ("non-limb") vertices: Hips, Spine, Spine1, Spine2, Neck,
//    Head and the Shoulder (clavicle) groups;
//  - a limb vertex v penetrates when it lies behind the body surface at its nearest body vertex
//    b: (x_v - x_b) . n_b < 0, with n_b the posed vertex normal of b (LBS normals), b found with
//    an exact 3D k-d tree over the posed body vertices;
//  - limb vertices that are within `margin` (default 5% of the height) of a body vertex in the
//    reference pose are left out: they form the band where a limb joins the body (armpit,
//    groin), where the nearest-vertex sign is meaningless even with no penetration at all;
//  - with ignore_rest (the default), limb vertices that already penetrate by this test in the
//    reference pose (overlapping pieces: KayKit's arms sunk into its body) are left out too, so
//    the rate measures what a motion causes (the same idea as the penetration metric's
//    reference-pose pairs, penetration_pairs.h);
//  - rate = penetrating limb vertices / counted limb vertices (0 when none is counted).
#pragma once

#include "engine/core/model.h"
#include "retarget/canon/canon_rig.h"
#include "retarget/contacts/vertex_groups.h"

#include <cstdint>
#include <span>
#include <vector>

namespace tactile {

class PenetrationRate {
public:
  /// Precomputes the limb and body vertex sets on the reference mesh of `c`. Throws
  /// tactile::Error when the character has no mesh, no limb or no body vertex.
  PenetrationRate(const Character& c, const CanonRig& rig, float margin = 0.05f,
                  bool ignore_rest = true);

  /// Rate for posed positions and normals (one per mesh vertex).
  double rate(std::span<const Vec3> positions, std::span<const Vec3> normals) const;

  int counted_limb_vertices() const { return int(limb_.size()); }
  /// Limb vertices left out because they penetrate in the reference pose (ignore_rest).
  int rest_penetrating_vertices() const { return rest_inside_; }
  int body_vertices() const { return int(body_.size()); }

private:
  std::vector<uint32_t> limb_; ///< limb vertices outside the attachment band
  std::vector<uint32_t> body_;
  int vertex_count_ = 0;
  int rest_inside_ = 0;
};

} // namespace tactile
