// The per-frame inputs of the energy E_full(t) (paper Eq. 1-9), in plain C++ (no torch): what
// the source says about frame t in the target's terms, the contacts to keep, and the previous
// output frame. Shared by the `optimize` method (FrameOptimizer), by ESO and by the network's
// training loss, which all evaluate the same energy (retarget/torch/energy_torch.h).
//
// Units: positions in metres; "velocity" is the per-frame displacement (metres per frame) from
// frame t-1 to frame t, as NKN's root velocity; heights h_A, h_B are CanonRig::height.
#pragma once

#include "retarget/canon/canon_rig.h"
#include "retarget/canon/settings.h"
#include "retarget/contacts/foot_contacts.h"

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

namespace tactile {

/// End effectors of E_ee (Eq. 9), in this order.
constexpr std::array<Canon, 4> kEnergyEndEffectors = {Canon::LeftHand, Canon::RightHand,
                                                      Canon::LeftFoot, Canon::RightFoot};
/// Foot joints of E_foot (Eq. 6), in the order of FrameInputs::foot_contact: heel = the foot
/// (ankle) joint, toe = the toe joint (which sits at the foot when the skeleton has no toe).
constexpr std::array<Canon, 4> kFootCanonJoints = {Canon::LeftFoot, Canon::LeftToeBase,
                                                   Canon::RightFoot, Canon::RightToeBase};

/// The source side of frame t, already expressed for the target (see source_frames()).
struct SourceFrame {
  /// theta_A of E_weak and the copy baseline's pose at t: the source's canonical local
  /// rotations transferred to the target's joint set (copy_canon_poses), hips = the copy's
  /// leg-scaled hips. Its rotations for joints the target lacks are identity and unused.
  CanonPose reference;
  /// o_A->B of E_weak: source hips displacement from t-1 to t, times leg_ratio(source, target).
  /// Zero at t = 0.
  Vec3 root_velocity = Vec3::Zero();
  /// g_A-dot / h_A of E_ee for kEnergyEndEffectors: source joint displacement t-1 -> t divided by
  /// the source height. Zero at t = 0.
  std::array<Vec3, 4> ee_velocity{};
  /// The source's kFootCanonJoints world positions at t times leg_ratio(source, target): what
  /// the source's planted feet do, in the target's scale (FootAnchors follows their motion
  /// during a contact).
  std::array<Vec3, 4> foot_position{};
};

/// (fps / reference_fps)^2 above the reference rate, else 1: E_foot's velocity part per
/// 1 / reference_fps seconds instead of per frame for clips faster than that. The reference is
/// the foot-contact detector's (FootContactSettings::reference_fps: 30, the paper's data; 0,
/// the detector's per-frame mode, gives 1). The per-frame displacement of a given speed shrinks as
/// 1 / fps, its square as 1 / fps^2: at 120 fps the paper's term charged a foot sliding at the
/// foot detector's limit 1/16 of what it charges at 30 fps. At 30 fps and below it is the
/// paper's term (at 24 fps the 0.64 of a per-1/30 s term let CesiumMan's walk onto Barbarian
/// slide more: network+eso foot accuracy 0.844 -> 0.823).
inline float foot_velocity_scale(float fps,
                                 float reference_fps = FootContactSettings{}.reference_fps) {
  if (!(reference_fps > 0) || !(fps > reference_fps)) return 1.0f;
  const float r = fps / reference_fps;
  return r * r;
}

/// Every frame's SourceFrame for a source motion given as canonical poses on `source`
/// (canon_poses_from_motion). Pure function; frames may be empty (empty result).
std::vector<SourceFrame> source_frames(const CanonRig& source, const CanonRig& target,
                                       const std::vector<CanonPose>& source_poses);

/// Everything E_full(t) needs besides the pose being scored.
struct FrameInputs {
  SourceFrame source;
  /// Target vertex pairs that must touch at t (E_j2j, Eq. 3); indices into the target mesh.
  std::vector<std::pair<uint32_t, uint32_t>> contacts;
  /// Ground contact at t of kFootCanonJoints: left heel, left toe, right heel, right toe (E_foot).
  std::array<bool, 4> foot_contact{};
  /// Where each planted foot joint should be at t (FootAnchors): horizontally, where the output
  /// planted it at the first frame of its current ground contact, moved by as much as the
  /// source's foot moved since (SourceFrame::foot_position; zero for a foot the source holds
  /// still, a rolling or sliding source foot keeps its motion); vertically, frame t-1's height
  /// (the paper's velocity term; E_foot's height term brings it to the floor). When
  /// foot_anchored[f] (the joint is in contact at t and was at t-1), E_foot's velocity term
  /// measures the joint's distance from foot_anchor[f] instead of its displacement from frame t-1,
  /// so a planted foot cannot creep a little every frame (EnergyWeights::foot_anchor; off: the
  /// paper's per-frame velocity).
  std::array<bool, 4> foot_anchored{};
  std::array<Vec3, 4> foot_anchor{};
  /// Factor on E_foot's velocity part (the displacement from t-1 or from the anchor; not the
  /// height): foot_velocity_scale(fps) of the clip being solved, so the term prices a foot's
  /// speed as the foot-contact detector judges it (30 cm/s at any frame rate), not its per-frame
  /// step. 1 at 30 fps, the paper's data rate and Eq. 6 as written.
  float foot_velocity_scale = 1.0f;
  /// The previous output frame (t-1), for the target's velocities (root, end effectors, feet).
  /// Null at t = 0: source.reference (the copy pose at t) then stands in for it, so velocities
  /// are measured from the copy pose (and the source's are zero at t = 0, see SourceFrame).
  /// Borrowed: must stay valid during the call that reads it.
  const CanonPose* previous = nullptr;
};

/// The planted positions of the foot joints along a motion retargeted frame by frame (online:
/// from the outputs of frames < t). Per joint of kFootCanonJoints: at the first output frame
/// of a ground contact the anchor records the output's offset from the source's (scaled) joint
/// (SourceFrame::foot_position); while the contact lasts the joint's place is the source's
/// joint plus that offset. (Not the copy pose's joint: on other proportions the copy's
/// planted feet slide, which is what the anchors are for.)
class FootAnchors {
public:
  /// Forgets every anchor (a new clip).
  void reset() { anchored_.fill(false); }
  /// Fills in.foot_anchored / foot_anchor for frame t (on `rig`, the target's) from the anchors
  /// of the frames before: joints in contact at t with an anchor (none when `enabled` is false).
  void apply(FrameInputs& in, bool enabled = true) const;
  /// After frame t's output `pose`: sets the anchors of the joints whose contact starts at t,
  /// drops those whose contact ended.
  void update(const CanonRig& rig, const FrameInputs& in, const CanonPose& pose);

private:
  std::array<bool, 4> anchored_{};
  std::array<Vec3, 4> offset_{}; // output - source foot at the contact's first frame
  std::array<Vec3, 4> last_{};   // the output's foot joints at the last frame (the anchors' y)
};

/// Each term of E_full(t) for one pose, unweighted, and the weighted total.
/// E_full(t) from its term values: lambda j2j + beta int + gamma foot + rho rot + root_weight
/// root + omega ee, for EnergyBreakdown and energy::FrameEnergyTerms (energy::e_full is the
/// same sum on tensors).
template <class Terms> double weighted_total(const Terms& t, const EnergyWeights& w) {
  return w.lambda * t.j2j + w.beta * t.penetration + w.gamma * t.foot + w.rho * t.weak_rotation +
         w.root_weight * t.weak_root + w.omega * t.ee;
}

struct EnergyBreakdown {
  double j2j = 0;           ///< E_j2j, mean squared distance of the contact pairs (m^2)
  double penetration = 0;   ///< E_int, cone-field penalty of the colliding triangle pairs
  double foot = 0;          ///< E_foot
  double weak_rotation = 0; ///< sum_j f_j ||R_B - R_A||^2 (f_j: torso_weight, energy_torch.h)
  double weak_root = 0;     ///< ||o_B - o_A->B||^2
  double ee = 0;            ///< E_ee
  double total = 0; ///< lambda j2j + beta int + gamma foot + rho rot + root_weight root + omega ee
  /// Triangle pairs intersecting on this pose (after the optimiser's rest-pose and
  /// adjacent-bone filters, see FrameOptimizerOptions).
  int colliding_pairs = 0;
  int contact_pairs = 0; ///< |V| of E_j2j
};

} // namespace tactile
