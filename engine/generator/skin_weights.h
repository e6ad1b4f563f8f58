// Skinning weights for a procedural body by heat diffusion ("bone heat", Baran and Popovic 2007).
//
// Each vertex is first given to the joint owning the primitive that dominates the implicit body
// there (the closest primitive), and to a heat source of strength H = 1 / d^2, d = distance to
// that primitive's axis. Solving (K + M H) w_j = M H [owner == j] per joint (K the cotangent
// stiffness matrix, M the lumped vertex areas) spreads each joint's region smoothly across its
// boundaries, wider where the limb is thicker. The solutions sum to one at every vertex. The
// largest `max_influences` are kept minus the largest dropped one (and a 2 % floor), then
// renormalised: weights fade out continuously instead of being cut, so the skinned surface has
// no steps. One sparse Cholesky factorisation serves all joints; single-threaded, so the
// result is deterministic.
#pragma once

#include "engine/core/model.h"
#include "engine/core/progress.h"
#include "engine/generator/implicit.h"

namespace tactile::gen {

/// Weights for `mesh` (closed manifold) over the skeleton joints owning primitives of `field`.
/// Inverse bind matrices are the inverses of the skeleton's rest world matrices.
/// Throws tactile::Error when the linear system cannot be factorised (a degenerate mesh).
Skin compute_skin_weights(const Mesh& mesh, const Skeleton& skeleton, const BodyField& field,
                          int max_influences = 4, const ProgressFn& progress = {});

} // namespace tactile::gen
