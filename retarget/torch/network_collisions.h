// The colliding triangle pairs of E_int for the network's training loss and for ESO, found the
// way the `optimize` method's FrameOptimizer finds them (retarget/torch/frame_optimizer.h), so
// all three minimise the same energy: triangles grouped by their dominant canonical owner and
// bone hops (retarget/contacts/vertex_groups.h), adjacent bone pairs skipped by the shared rule
// of retarget/contacts/adjacent_bones.h, pairs that already intersect in the reference pose
// ignored, then the geodesic weights of Eq. 5. Torch-free.
#pragma once

#include "engine/geometry/collision.h"
#include "engine/geometry/geodesic.h"
#include "retarget/canon/canon_rig.h"
#include "retarget/canon/settings.h"

#include <optional>
#include <vector>

namespace tactile::net {

class EnergyCollisions {
public:
  /// Built once per target (a mesh is required; throws tactile::Error otherwise or when the
  /// rig does not match the mesh).
  EnergyCollisions(const Character& target, const CanonRig& rig,
                   bool ignore_rest_intersections = true, int skip_adjacent_hops = 2);

  /// Detects on `positions` (V x 3 floats of the posed target) and fills the kept pairs with
  /// their weights (pairs of weight 0 dropped). `table` may be null when the weights need no
  /// geodesics (geodesic off or strength 0). Not thread-safe.
  void detect(const float* positions, const EnergyWeights& w, const GeodesicTable* table,
              std::vector<TrianglePair>& pairs, std::vector<float>& weights);

  int vertex_count() const { return vertex_count_; }
  const std::vector<std::array<uint32_t, 3>>& triangles() const { return triangles_; }
  int rest_pairs() const { return int(rest_pairs_.size()); }

private:
  int vertex_count_ = 0;
  std::vector<std::array<uint32_t, 3>> triangles_;
  std::optional<CollisionDetector> detector_;
  std::vector<TrianglePair> rest_pairs_, found_, kept_;
  std::vector<float> all_weights_;
};

} // namespace tactile::net
