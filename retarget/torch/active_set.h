// The active set of E_full(t)'s geometric terms after one collision detection, shared by the
// `optimize` method (frame_optimizer.cpp) and ESO (eso.cpp): the vertex subset that the
// self-contact pairs and the colliding triangles need (only these are skinned
// differentiably), the contact pairs and the weighted triangle pairs re-indexed into it.
//
// INTERNAL: include only from retarget/torch/*.cpp (it pulls in <torch/torch.h>).
#pragma once

#include "engine/geometry/collision.h"
#include "retarget/torch/energy_torch.h"

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

namespace tactile::energy {

struct ActiveSet {
  SkinRows rows;         ///< the subset's skinning rows
  ContactPairs contacts; ///< E_j2j pairs into the subset
  PenetrationPairs pen;  ///< E_int triangles (into the subset), pairs and weights
  bool has_contacts = false, has_pen = false;

  /// Adds E_j2j and E_int at the pose `fk` to `t` (nothing when the set is empty).
  void add_terms(const TorchRig& rig, const CanonFk& fk, Terms& t) const;
};

/// Builds active sets for one mesh; holds the scratch slots, so not thread-safe.
class ActiveSetBuilder {
public:
  ActiveSetBuilder() = default;
  ActiveSetBuilder(int vertex_count, std::vector<std::array<uint32_t, 3>> triangles);

  /// `contacts` (vertex pairs of the mesh; pass none when lambda is 0), the colliding
  /// `pairs` with their Eq. 5 `weights` (pairs of weight <= 0 are left out), sigma of E_int.
  ActiveSet build(const TorchRig& rig, const std::vector<std::pair<uint32_t, uint32_t>>& contacts,
                  const std::vector<TrianglePair>& pairs, const std::vector<float>& weights,
                  double sigma);

private:
  std::vector<std::array<uint32_t, 3>> triangles_;
  std::vector<int> vertex_slot_, triangle_slot_; // -1 = not in the subset
};

} // namespace tactile::energy
