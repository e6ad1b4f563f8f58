// The differentiable energy E_full(t) of the paper (Eq. 1-9) in LibTorch: canonical FK and
// skinning (the torch twins of canon_fk / canon_skin in retarget/canon/canon_rig.h, equal to
// them to float precision), each energy term, and rotation helpers. Batched: every function
// takes N frames along dimension 0 (callers flatten [B, T] to N = B*T) and returns one value
// per frame ([N]), so the per-frame optimiser (N = 1), ESO and the network's training loss
// all use this one implementation.
//
// INTERNAL: include only from retarget/torch/*.cpp (it pulls in <torch/torch.h>). Everything is
// float32 on the CPU; index tensors are int64.
//
// Rotation distance of E_weak: the squared Frobenius norm ||R_B - R_A||_F^2 of the local
// rotation matrices (= 8 sin^2(angle/2), ~2 angle^2 for small angles): smooth everywhere, no
// quaternion sign to align, and usable with any rotation representation (the network's 6D).
#pragma once

#include "retarget/canon/canon_rig.h"
#include "retarget/canon/settings.h"
#include "retarget/torch/frame_inputs.h"

#include <torch/torch.h>

#include <array>
#include <cstdint>
#include <vector>

namespace tactile::energy {

using torch::Tensor;

/// Columns of a dense canonical skinning row: 3 per joint (the weighted offsets), then 1 per
/// joint (the weights). See TorchRig::skin.
constexpr int kSkinColumns = 4 * kCanonCount;

/// A CanonRig as tensors, built once per character (immutable afterwards; share freely).
struct TorchRig {
  Tensor present;        ///< [22] bool: the character has the canonical joint
  Tensor present_weight; ///< [22] float 0/1, same
  bool all_present = true;
  Tensor offsets; ///< [22, 3] P_c - P_parent(c) (zero for the hips)
  /// Dense canonical skinning: vertex v = skin[v] . [R_c^T rows; p_c] + skin_const[v], i.e.
  /// x_v = sum_c (R_c a_vc + w_vc p_c) + b_v, a_vc = w offset (summed per canonical owner),
  /// w_vc the owner's weight, b_v the weighted offsets of influences with no owner (static
  /// joints). skin [V, kSkinColumns]; skin_const [V, 3]. Empty (V = 0) without a mesh.
  Tensor skin, skin_const;
  float height = 0, ground = 0;
  std::array<float, 4> foot_height{}; ///< rest height over the ground of kFootCanonJoints
  Tensor foot_level;                  ///< [4] ground + foot_height (the y of contact)
  // FK by tree depth: level l holds the canonical joints at depth l, in canonical order.
  std::vector<Tensor> level_joints;  ///< [n_l] canonical indices
  std::vector<Tensor> level_parent;  ///< [n_l] index of each joint's parent inside level l-1
  std::vector<Tensor> level_offsets; ///< [n_l, 3, 1] offsets of the level's joints
  Tensor level_order_inverse;        ///< [22] position of canonical joint c in cat(levels)
  int vertex_count() const { return skin.defined() ? int(skin.size(0)) : 0; }

  /// Throws tactile::Error when the rig's skinning tables are inconsistent.
  static TorchRig build(const CanonRig& rig);
};

// ---- rotations -------------------------------------------------------------------------------

/// Unit quaternions in Eigen coefficient order (x, y, z, w), [..., 4] (normalised here) ->
/// rotation matrices [..., 3, 3].
Tensor quat_to_matrix(const Tensor& q);
/// Axis-angle vectors [..., 3] -> rotation matrices exp([a]x) [..., 3, 3] (exact at zero).
Tensor axis_angle_to_matrix(const Tensor& a);
/// The continuous 6D representation (Zhou et al.: the first two columns, Gram-Schmidt),
/// [..., 6] -> [..., 3, 3]. For the network's rotation head.
Tensor matrix_from_6d(const Tensor& d6);
/// Local rotations [N, 22, 3, 3] and hips [N, 3] of canonical poses (N = poses.size()).
Tensor pose_rotations(const std::vector<CanonPose>& poses);
Tensor pose_hips(const std::vector<CanonPose>& poses);
/// Back to a CanonPose from one frame's local rotations [22, 3, 3] and hips [3] (detached).
CanonPose pose_from_tensors(const Tensor& local, const Tensor& hips);

// ---- canonical FK and skinning ------------------------------------------------------------

struct CanonFk {
  Tensor rot; ///< [N, 22, 3, 3] world rotations D_c
  Tensor pos; ///< [N, 22, 3] world positions p_c
};
/// canon_fk: local [N, 22, 3, 3] (ignored for joints the rig lacks), hips [N, 3]. One fused
/// autograd node (plain loops forward, analytic backward). Throws tactile::Error on wrong shapes.
CanonFk canon_fk(const TorchRig& rig, const Tensor& local, const Tensor& hips);
/// The same from standard torch ops, vectorised by tree depth (8 levels); the fused version is
/// tested against it. Slower at batch 1 (op overhead), comparable at large batches.
CanonFk canon_fk_ops(const TorchRig& rig, const Tensor& local, const Tensor& hips);

/// One frame of canonical FK on plain arrays (the loops of canon_fk): offsets [22 * 3],
/// present [22], local l [22 * 9] row-major, hips [3] -> world rotations d [22 * 9], positions
/// p [22 * 3].
void fk_frame_forward(const float* offsets, const bool* present, const float* l, const float* hips,
                      float* d, float* p);
/// Its reverse pass: gd [22 * 9] and gp [22 * 3] (dE/dd, dE/dp; overwritten as scratch) ->
/// gl [22 * 9] (dE/dl, overwritten) and gh [3] (dE/dhips, overwritten).
void fk_frame_backward(const float* offsets, const bool* present, const float* l, const float* d,
                       float* gd, float* gp, float* gl, float* gh);

/// Rows of TorchRig::skin for a vertex subset.
struct SkinRows {
  Tensor rows;  ///< [S, kSkinColumns]
  Tensor konst; ///< [S, 3]
  int size() const { return rows.defined() ? int(rows.size(0)) : 0; }
};
SkinRows skin_rows(const TorchRig& rig, const Tensor& vertices /* [S] int64 */);
SkinRows skin_rows_all(const TorchRig& rig);
/// canon_skin of the given rows: [N, S, 3].
Tensor canon_skin(const CanonFk& fk, const SkinRows& rows);

// ---- energy terms (each [N]) --------------------------------------------------------------

/// E_j2j (Eq. 3) per frame: mean over that frame's pairs of ||v_i - v_j||^2, 0 without pairs.
struct ContactPairs {
  Tensor first, second; ///< [P] flat indices into verts.view({N*S, 3})
  Tensor frame;         ///< [P] frame of each pair
  Tensor inv_count;     ///< [N] 1 / pairs of the frame (0 without)
  int frames = 0;
  /// `pairs[n]` are (i, j) indices into S for frame n (N = pairs.size()).
  static ContactPairs build(const std::vector<std::vector<std::pair<uint32_t, uint32_t>>>& pairs,
                            int S);
};
Tensor e_j2j(const Tensor& verts /* [N, S, 3] */, const ContactPairs& pairs);

/// Colliding triangle pairs for E_int (Eq. 4) over N frames of the same S vertices.
struct PenetrationPairs {
  std::vector<std::array<uint32_t, 3>> triangles; ///< vertex indices into S
  std::vector<std::vector<uint32_t>> pairs;       ///< per frame: 2 triangle indices per pair
  std::vector<std::vector<float>> weights;        ///< per frame: one weight per pair (Eq. 5)
  double sigma = 0.5; ///< cone field parameter, in the units of the positions given to it
};
/// E_int of the energy, per frame: the cone field on HEIGHT-NORMALISED positions,
/// e_int_raw(verts / rig.height), so sigma is in units of the target height (as in the
/// penetration metric, retarget/metrics/metrics.h) and E_int has one scale for any character
/// size or file unit. Every user of the energy (optimize, ESO, training) goes through this.
Tensor e_int(const TorchRig& rig, const Tensor& verts /* [N, S, 3] */,
             const PenetrationPairs& pairs);
/// The cone field (retarget/penetration/cone_field.h) on the positions as given, wrapped as an
/// autograd Function: forward evaluates it (and its gradient when verts requires grad),
/// backward scales the saved gradient. The pairs are held fixed (piecewise constant).
Tensor e_int_raw(const Tensor& verts /* [N, S, 3] */, const PenetrationPairs& pairs);

struct FrameConstants;

/// E_foot (Eq. 6): sum over the flagged kFootCanonJoints of (|g_t - g_{t-1}|^2 + y^2) / h_B, with
/// y = g_t.y - ground - rest foot height (zero = contact). pos, prev_pos [N, 22, 3]; flags [N, 4].
Tensor e_foot(const TorchRig& rig, const Tensor& pos, const Tensor& prev_pos, const Tensor& flags);
/// The same with the frames' foot anchors (FrameConstants::foot_anchored, foot_anchor): an
/// anchored joint's displacement is measured from its anchor instead of from prev_pos; the
/// displacement's square is multiplied by FrameConstants::foot_velocity_scale.
Tensor e_foot(const TorchRig& rig, const Tensor& pos, const Tensor& prev_pos,
              const FrameConstants& k);
/// The joints whose E_weak rotation term EnergyWeights::torso_weight scales: the spine chain, whose
/// rotations move the head and both arms (the shoulders move one arm: they stay at 1).
inline constexpr Canon kTorsoJoints[] = {Canon::Spine, Canon::Spine1, Canon::Spine2, Canon::Neck,
                                         Canon::Head};
/// The factor of each canonical joint in E_weak's rotation term: `torso` for kTorsoJoints, else 1.
std::array<float, kCanonCount> weak_rotation_factors(double torso);
/// rho-less first half of E_weak (Eq. 8): sum over present joints of ||R_B - R_A||_F^2, the
/// kTorsoJoints' terms times `torso` (EnergyWeights::torso_weight; 1: the paper's).
/// local_b, local_a [N, 22, 3, 3].
Tensor e_weak_rotation(const TorchRig& rig, const Tensor& local_b, const Tensor& local_a,
                       double torso = 1.0);
/// Second half of E_weak: ||o_B - o_A->B||^2; both [N, 3].
Tensor e_weak_root(const Tensor& root_velocity_b, const Tensor& root_velocity_a);
/// E_ee (Eq. 9): sum over kEnergyEndEffectors of ||(g_t - g_{t-1}) / h_B - source||^2;
/// source_ee [N, 4, 3] (= SourceFrame::ee_velocity).
Tensor e_ee(const TorchRig& rig, const Tensor& pos, const Tensor& prev_pos,
            const Tensor& source_ee);

/// Each term per frame ([N]); undefined tensors count as zero.
struct Terms {
  Tensor j2j, penetration, foot, weak_rotation, weak_root, ee;
};
/// E_full = lambda j2j + beta int + gamma foot + rho rot + root + omega ee, [N].
Tensor e_full(const Terms& t, const EnergyWeights& w);

// ---- FrameInputs as tensors ---------------------------------------------------------------

/// The constant tensors of a batch of FrameInputs (N = inputs.size()).
struct FrameConstants {
  Tensor reference_rot;       ///< [N, 22, 3, 3] theta_A
  Tensor root_velocity;       ///< [N, 3] o_A->B
  Tensor copy_hips;           ///< [N, 3] the copy pose's hips h_copy(t) (EnergyWeights::root_pull)
  Tensor ee_velocity;         ///< [N, 4, 3]
  Tensor foot_flags;          ///< [N, 4] 0/1
  Tensor foot_anchored;       ///< [N, 4] 0/1 (FrameInputs::foot_anchored)
  Tensor foot_anchor;         ///< [N, 4, 3] (FrameInputs::foot_anchor; zero where not anchored)
  Tensor foot_velocity_scale; ///< [N] (FrameInputs::foot_velocity_scale)
  static FrameConstants build(const std::vector<const FrameInputs*>& inputs);
};
/// The root velocity E_weak compares o_B with: o_A->B + pull (h_copy - prev_hips - o_A->B)
/// (EnergyWeights::root_pull; pull 0 returns k.root_velocity). prev_hips [N, 3].
Tensor weak_root_target(const FrameConstants& k, const Tensor& prev_hips, double pull);

} // namespace tactile::energy
