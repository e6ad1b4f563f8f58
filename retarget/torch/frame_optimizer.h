// The `optimize` method's core: per frame, online, minimise E_full(t) (paper Eq. 1-9) over the
// target's canonical local rotations and its root velocity, warm-started from a given pose
// (the previous frame's solution; the copy pose at t = 0). Also scores a pose term by term
// (EnergyBreakdown) for reports and the viewer.
//
// Plain C++ interface: LibTorch stays inside retarget/torch/*.cpp (pimpl). The energy itself is
// retarget/torch/energy_torch.h, shared with the network's training and ESO.
//
// Per solve: collision pairs are detected on detached positions (full mesh, fast CPU skinning)
// every `redetect_every` iterations and held fixed in between; the differentiable skinning runs
// only on the vertices the active terms need (contact pair vertices, colliding triangles).
// E_int is evaluated on height-normalised vertices (v / h_B, sigma in units of the height), as
// the penetration metric (retarget/metrics/metrics.h) does, so its scale is the same for any
// character size or file unit.
// Parameterisation: an axis-angle offset per canonical joint applied to the warm start's local
// rotation (R = R_warm exp([a]x)), and the root velocity o_B (hips_t = hips_{t-1} + o_B).
#pragma once

#include "engine/core/model.h"
#include "engine/geometry/geodesic.h"
#include "retarget/canon/canon_rig.h"
#include "retarget/canon/settings.h"
#include "retarget/torch/frame_inputs.h"

#include <memory>

namespace tactile {

enum class FrameSolver { Adam, Lbfgs };

/// Tuning of the per-frame optimiser beyond RetargetSettings (iterations, step, weights).
struct FrameOptimizerOptions {
  /// Adam (measured default; the L-BFGS figures are in README "Root step and root pull") or L-BFGS
  /// (strong-Wolfe line search, lr 1; `iterations` then bounds the energy evaluations, up to
  /// the few extra ones a line search may take to finish its step; `step` is unused).
  FrameSolver solver = FrameSolver::Adam;
  /// Collision pairs are re-detected every this many iterations (>= 1); 0 = once per frame;
  /// -1 (default) = the settings' interval, redetect_of(RetargetSettings).
  int redetect_every = -1;
  /// Re-detect collisions on the last iterate and return the best of the warm start, the
  /// re-detection points and the last iterate by their true E_full (pairs detected at that
  /// pose), so a solve never returns a pose worse than its warm start. Costs one detection.
  bool verify_final = true;
  /// Stop when every gradient component is below this (energy units per radian / metre).
  double gradient_tolerance = 1e-6;
  /// Triangle pairs that already intersect in the reference (bind) pose are not penetrations
  /// to remove (overlapping mesh parts at the shoulders, hips, clothing): skip them in E_int.
  bool ignore_rest_intersections = true;
  /// Adjacent bone pairs not tested in E_int (retarget/contacts/adjacent_bones.h, the rule
  /// the network and the penetration metric share): pairs of canonical bones at most this many
  /// apart on the target's skeleton, except pairs two apart on one connected piece of the mesh
  /// (there the geodesic weights of Eq. 5 soften the folds, so an upper arm sinking into a
  /// bulky torso is penalised); -1 keeps every pair. Characters made of overlapping pieces
  /// (the GDQuest mannequin: ~1500 such pairs in every pose) need the skip.
  int skip_adjacent_hops = 2;
  /// Intra-op threads of LibTorch and of OpenBLAS (process-wide; TOOLCHAIN.md pitfall 7); 0
  /// leaves them as they are. 1 is the default at batch 1: the ops are too small to split and idle
  /// workers spin (perf showed the same for ESO and training, assets/network/README.md). Collision
  /// detection uses both cores anyway.
  int threads = 1;
  /// E_full(t) and its gradient as one autograd node in plain loops (frame_energy.h) instead
  /// of ~50 small torch ops; the same values to float precision. Off: the op-based energy
  /// (kept as the reference the fused one is tested against, and for `bench retarget`).
  bool fused_energy = true;
};

/// What one solve did.
struct FrameSolveStats {
  int iterations = 0;        ///< optimiser steps taken
  int evaluations = 0;       ///< energy + gradient evaluations
  int detections = 0;        ///< collision detections
  double energy_start = 0;   ///< E_full of the warm start (with the first detection's pairs)
  double energy_end = 0;     ///< E_full of the returned pose (verify_final: its own pairs)
  int colliding_pairs = 0;   ///< pairs of the last detection
  int skinned_vertices = 0;  ///< largest differentiable skinning subset over the detections
  double detect_seconds = 0; ///< wall time in collision detection and subset building
  double energy_seconds = 0; ///< wall time in energy + gradient evaluations (torch)
  double step_seconds = 0;   ///< wall time in the optimiser's own steps
};

/// Per-frame optimiser for one (source, target) pair. Not copyable; one instance per thread.
class FrameOptimizer {
public:
  /// `target` needs a mesh for E_j2j and E_int (without one those terms are 0 and contacts
  /// are refused). The target rig is copied; the source side of the energy comes in through
  /// SourceFrame (source_frames()), the source rig is only checked (height, leg length).
  /// `geodesic` (optional, shared) is a table built on target.mesh; when null and the weights
  /// need it (geodesic on, strength > 0), one is built here (~1 s at 10k vertices).
  /// Throws tactile::Error on invalid settings (validate()) or options, a rig that does not
  /// match the character, or a table of another vertex count.
  FrameOptimizer(const Character& target, const CanonRig& target_rig, const CanonRig& source_rig,
                 const RetargetSettings& settings, const FrameOptimizerOptions& options = {},
                 std::shared_ptr<const GeodesicTable> geodesic = nullptr);
  ~FrameOptimizer();
  FrameOptimizer(FrameOptimizer&&) noexcept;
  FrameOptimizer& operator=(FrameOptimizer&&) noexcept;
  FrameOptimizer(const FrameOptimizer&) = delete;
  FrameOptimizer& operator=(const FrameOptimizer&) = delete;

  /// Minimises E_full(t) from `warm_start` (its rotations and hips are the initial guess; the
  /// initial root velocity is warm_start.hips - previous.hips). Returns the optimised pose
  /// (identity local rotation for joints the target lacks). Returns warm_start unchanged when
  /// its gradient is already below the tolerance. Throws tactile::Error on a contact vertex out
  /// of range or non-finite input.
  CanonPose solve(const FrameInputs& in, const CanonPose& warm_start);
  /// Stats of the last solve().
  const FrameSolveStats& last_stats() const;

  /// Every term of E_full(t) for `pose`, with collisions detected on it.
  EnergyBreakdown evaluate(const FrameInputs& in, const CanonPose& pose);

  /// Changes weights, iterations and step (the rest of the settings is ignored). Rebuilds the
  /// geodesic table only if newly needed. Throws tactile::Error like the constructor.
  void set_settings(const RetargetSettings& settings);
  void set_options(const FrameOptimizerOptions& options);
  const RetargetSettings& settings() const;
  const FrameOptimizerOptions& options() const;
  /// Triangle pairs intersecting in the bind pose (skipped when ignore_rest_intersections).
  int rest_intersection_count() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Warm start for frame t > 0 from the previous frame's solution: its correction relative to
/// its reference is carried to this frame's reference, R_c = R_ref(t) R_ref(t-1)^-1 R_sol(t-1)
/// per joint (so the optimiser starts where it left off, moved along with the source), and
/// hips = previous hips + the source's scaled root velocity (so the initial o_B is o_A->B).
/// At t = 0 use source.reference (the copy pose).
CanonPose warm_start_from(const CanonPose& previous_solution, const SourceFrame& previous_source,
                          const SourceFrame& source);
/// Variant that keeps the previous solution's rotations as they are, not moved along with the
/// source (kept for comparison; the method uses warm_start_from).
CanonPose warm_start_previous(const CanonPose& previous_solution, const SourceFrame& source);

} // namespace tactile
