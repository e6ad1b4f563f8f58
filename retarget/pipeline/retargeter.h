// The Retargeter: the one API the CLI (`tactile retarget`, `eval`, `render`), the viewer and
// the benchmarks call. Built once per (source character, source motion, target character): it
// maps both skeletons onto the canonical humanoid, aligns their rest poses, detects the
// source's self-contacts and foot contacts and transfers them to the target through the vertex
// correspondence. run() then retargets with any method and settings (RetargetSettings, the same
// struct the CLI flags and the viewer sliders fill), reporting progress and honouring
// cancellation, and returns the target Motion with everything a viewer needs to draw without
// recomputing: per-frame source contacts, transferred target pairs, foot contacts, penetrating
// triangle pairs of the result, and the metrics.
//
// Methods: copy (rest-aligned rotation copy, hips scaled by the leg ratio), copy-ik (copy +
// SAN-style foot fix), optimize (per-frame online minimisation of E_full(t), warm-started from
// the previous frame), network / network+eso / network+ik (geometry-conditioned RNN,
// encoder-space optimisation, network + foot IK).
#pragma once

#include "engine/core/model.h"
#include "engine/core/progress.h"
#include "engine/geometry/collision.h"
#include "retarget/canon/canon_rig.h"
#include "retarget/canon/settings.h"
#include "retarget/contacts/contact_analysis.h"
#include "retarget/metrics/metrics.h"

#include <memory>
#include <span>
#include <string>
#include <vector>

namespace tactile {

class GeodesicTable;

struct RetargetResult {
  RetargetSettings settings;
  Motion motion;                ///< on the target skeleton
  std::vector<CanonPose> poses; ///< the same motion in the common frame
  /// Per frame, triangle pairs of the target mesh that intersect in the result (excluding
  /// pairs that share a vertex and pairs that already intersect in the bind pose, as the
  /// penetration metric does) for the viewer's red overlay.
  std::vector<std::vector<TrianglePair>> penetrating;
  Metrics metrics;
  bool has_metrics = false;
  double seconds = 0;           ///< wall time of run() without metrics
  double frames_per_second = 0; ///< frames / seconds
  std::vector<std::string> warnings;
};

struct RunOptions {
  bool metrics = true;     ///< compute the Table-1 metrics of the result
  bool penetrating = true; ///< per-frame penetrating triangle pairs of the result
  /// Frames to retarget, [first, last); last = -1 means to the end. (Online methods still run
  /// from frame 0 up to `last`; frames before `first` are then dropped.)
  int first = 0, last = -1;
  /// Ground truth on the target's skeleton for the position error (MetricsCase::reference);
  /// borrowed, may be null (then the error is against `copy`).
  const Motion* reference = nullptr;
  /// optimize and network+eso evaluate E_full(t) as one fused node (retarget/torch/
  /// frame_energy.h) and ESO takes plain C++ steps (eso_kernel.h); false: LibTorch autograd
  /// through the op-based terms (the same values to float precision; slower, for `bench
  /// retarget`).
  bool fused_energy = true;
};

class Retargeter {
public:
  /// Precomputes maps, rigs, contacts, correspondence. `source` needs a mesh for self-contacts
  /// (without one, the result has no self-contact constraints and a warning says so); `target`
  /// needs a mesh for the geometric terms. The motion must be on the source's skeleton.
  /// Throws tactile::Error (unmappable skeletons, a motion that does not fit, no frames).
  Retargeter(const Character& source, const Motion& motion, const Character& target,
             const ProgressFn& progress = {});
  ~Retargeter();
  Retargeter(const Retargeter&) = delete;
  Retargeter& operator=(const Retargeter&) = delete;

  /// Retargets with `settings` (validated first). progress may cancel (throws Cancelled).
  RetargetResult run(const RetargetSettings& settings, const ProgressFn& progress = {},
                     const RunOptions& options = {});

  /// The metrics of a motion on the target's skeleton (the source motion's frames and rate),
  /// as run() scores its result: at the metrics' own settings (MetricsSettings: sigma 0.5,
  /// geodesic weights on), whatever the energy's sigma and geodesic weighting, so figures of
  /// runs at different weights compare (`tactile metrics --sigma --geodesic` measures
  /// at others); the position error against `reference` when given (else against copy). E.g. a
  /// ground truth's own figures (`tactile eval --methods reference`). Needs a target mesh.
  Metrics evaluate(const Motion& result, const Motion* reference = nullptr,
                   const ProgressFn& progress = {}) const;

  /// Re-solves one frame for the viewer's "live" mode: the result's pose at `frame` computed
  /// with `settings`, warm-started from `previous` (the result's frame - 1) when the method is
  /// iterative. Cheap for copy; one optimiser solve for optimize. `earlier`: the result's
  /// frames before `frame`, from which the planted feet's anchors are set as in the run
  /// (EnergyWeights::foot_anchor; empty: none, E_foot then compares with `previous` only).
  CanonPose solve_frame(const RetargetSettings& settings, int frame, const CanonPose* previous,
                        const CanonPose& warm_start, std::span<const CanonPose> earlier = {});

  const Character& source() const;
  const Character& target() const;
  const Motion& source_motion() const;
  const CanonRig& source_rig() const;
  const CanonRig& target_rig() const;
  const ContactAnalysis& contacts() const;
  /// Source vertex -> target vertex (empty when the source has no mesh).
  const std::vector<uint32_t>& correspondence() const;
  /// Per frame, the target vertex pairs that must touch: the transferred contacts within reach
  /// (retarget/contacts/reach_gate.h; the dropped ones are named in warnings()).
  const std::vector<std::vector<TargetPair>>& target_pairs() const;
  /// The source motion in the common frame.
  const std::vector<CanonPose>& source_poses() const;
  /// The copy baseline's poses (the reference of the position metric).
  const std::vector<CanonPose>& copy_poses() const;
  const std::vector<std::string>& warnings() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A detector for the red overlay of `mesh` (the bind pose of `rig`'s character): the pairs the
/// penetration metric and E_int test (penetration_pairs.h: not parent and child bones, nor bones
/// two apart on separate pieces, nor pairs already intersecting in the bind pose), so the red is
/// what the figure counts, not the creases of every bent knee and elbow.
std::unique_ptr<CollisionDetector> overlay_detector(const Mesh& mesh, const CanonRig& rig);

/// Triangle pairs of `mesh` posed at `positions` that intersect (shared-vertex pairs skipped).
std::vector<TrianglePair> penetrating_pairs(CollisionDetector& detector,
                                            const std::vector<Vec3>& positions);

} // namespace tactile
