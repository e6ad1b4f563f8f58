// One frame's E_full(t) as a single autograd node, for the batch-1 hot loops: the per-frame
// optimiser (frame_optimizer.cpp) and ESO (eso.cpp). Canonical FK, skinning of the active
// vertex subset and every term (E_j2j, E_int, E_foot, E_weak, E_ee) run in plain loops with
// their analytic reverse pass, instead of ~50 small torch ops and their backward nodes per
// evaluation. The value and the gradients equal the op-based energy of energy_torch.h
// (canon_fk, ActiveSet::add_terms, e_foot, e_weak_*, e_ee, e_full) to float precision; a test
// checks both. Training (batched over clips) keeps the op-based path.
//
// INTERNAL: include only from retarget/torch/*.cpp (it pulls in <torch/torch.h>).
#pragma once

#include "retarget/torch/active_set.h"
#include "retarget/torch/energy_torch.h"

namespace tactile::energy {

/// The constants of one frame's energy (all borrowed; they must outlive the returned tensor's
/// backward pass).
struct FrameEnergyInputs {
  FrameEnergyInputs() = default;
  FrameEnergyInputs(const TorchRig& r, const ActiveSet* a, const FrameConstants& c,
                    const EnergyWeights& w, bool feet, Tensor hips, Tensor pos)
      : rig(&r), active(a), k(&c), weights(w), any_foot(feet), prev_hips(std::move(hips)),
        prev_pos(std::move(pos)) {}

  const TorchRig* rig = nullptr;
  const ActiveSet* active = nullptr; ///< nullptr: no E_j2j / E_int
  const FrameConstants* k = nullptr; ///< N = 1
  EnergyWeights weights;
  bool any_foot = false; ///< E_foot only when some foot is flagged (as the op-based callers)
  Tensor prev_hips;      ///< [1, 3]
  Tensor prev_pos;       ///< [1, 22, 3] joint positions of frame t-1
};

/// Each term's unweighted value at one pose (what e_full sums, before the weights).
struct FrameEnergyTerms {
  double j2j = 0, penetration = 0, foot = 0, weak_rotation = 0, weak_root = 0, ee = 0;
  double total = 0; ///< weighted sum, E_full(t)
};

/// The same on plain arrays: local [22 * 9] row-major, root velocity o [3]. When `gl` is not
/// null, dE/dlocal is written to gl [22 * 9] and dE/do to go [3]. Returns E_full(t).
/// The caller checks the inputs (fused_frame_energy does).
double frame_energy(const FrameEnergyInputs& in, const float* local, const float* o, float* gl,
                    float* go, FrameEnergyTerms* terms = nullptr);

/// E_full(t) [1] of local rotations [1, 22, 3, 3] and root velocity o_B [1, 3] (hips =
/// prev_hips + o_B), differentiable in both. `terms` (optional) receives the term values.
Tensor fused_frame_energy(const FrameEnergyInputs& in, const Tensor& local,
                          const Tensor& root_velocity, FrameEnergyTerms* terms = nullptr);

} // namespace tactile::energy
