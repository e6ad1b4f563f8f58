// Transferred self-contacts the target cannot reach: the source's contacts are kept on the target
// through the vertex correspondence (section 3.4), which assumes comparable proportions. When
// they differ a lot (a chibi character's huge gloved hands touch its thighs near the knee; the
// realistic target's hands hang 40 cm above the matching thigh point), reaching the contact
// means bending the whole body over, and E_j2j (a squared distance, lambda 1000) outweighs every
// other term. The gap of a contact in a frame is the mean distance of its transferred pairs in
// the copy pose (the source's rotations on the target), as a share of the target's height, less
// the source's own (its pairs in its canonical pose, as a share of its height) when the source
// side is given: what the target's proportions add.
//
// An episode is a run of consecutive frames with the same hand-part contact. When the median gap
// of an episode is over the slide limit (10 %), the contact slides to where the target's hand
// is: each pair keeps its target hand vertex and takes, as its other vertex, the vertex of the
// same target part nearest to that hand vertex in the copy pose of the frame where the hand
// vertex first appears in the episode (so the point stays put through the episode, as the
// source's does). The hand then rests on the same part (the thigh beside it rather than the knee
// far below it). A slid contact still over the reach limit (15 %: the part is out of reach
// itself), or a frame over it in an episode that was not slid, is not enforced. The contact
// metric (metrics.h) counts every pair of `measured`: the slid pairs for slid contacts, the
// correspondence's for the others. The copy pose carries the source's rotations only, as
// retargeting does: without the source side, a contact the source makes by translating a limb
// joint is judged without that translation.
#pragma once

#include "retarget/canon/canon_rig.h"
#include "retarget/contacts/contact_analysis.h"

#include <cstdint>
#include <string>
#include <vector>

namespace tactile {

struct ReachGateSettings {
  /// Largest mean gap of a contact's transferred pairs in the copy pose, as a share of the
  /// target height, that the energy still pulls closed (0.15: 27 cm on a 1.8 m character;
  /// the generated body-shape cases stay below 0.08; 0 or less: every contact is enforced).
  float max_gap_share = 0.15f;
  /// Episodes whose median gap is over this share slide to the nearest point of the part (when
  /// `slide`; the smaller of this and max_gap_share). 0.10: a contact 11-15 % apart is in reach,
  /// but pulling the hand there across a bulkier body sinks it in (the Monk's fists on its thighs
  /// onto the generated bulky: penetration 0.020 for copy, 0.672 for network+eso pulling them
  /// closed, 0.104 slid; the generated eval cases stay below 0.05, CesiumMan walk -> Barbarian
  /// at 0.097).
  float slide_gap_share = 0.10f;
  /// Out-of-reach episodes slide to the nearest point of the same part (the file comment);
  /// false: they keep the correspondence's pairs and are not enforced.
  bool slide = true;
};

/// The source's side, optional: its rig (with canonical skinning) and canonical poses (one per
/// frame). With it, a contact's gap is measured beyond the source's own: the distance of the
/// source's pairs in its canonical pose (rotations and hips only) is subtracted, so a contact
/// the source makes by translating a limb joint (lost in every canonical pose) is not taken
/// for one the target's proportions put out of reach.
struct ReachGateSource {
  const CanonRig* rig = nullptr;
  const std::vector<CanonPose>* poses = nullptr;
};

struct ReachGateResult {
  std::vector<std::vector<TargetPair>> pairs;    ///< per frame: the pairs of the kept contacts
  std::vector<std::vector<TargetPair>> measured; ///< per frame: the pairs of every contact
  int dropped = 0;                               ///< (frame, contact) instances not enforced
  int contacts = 0;                              ///< (frame, contact) instances in all
  int slid = 0;        ///< (frame, contact) instances slid to the nearest point of the part
  int slid_frames = 0; ///< frames with at least one slid contact
  float min_slid_from = 0, max_slid_from = 0; ///< their correspondence gap, share of the height
  float max_slid_to = 0;                      ///< largest gap after sliding
  std::vector<std::string> slid_names;        ///< "LeftHand-LeftUpLeg", once each
  int dropped_frames = 0;                     ///< frames with at least one contact not enforced
  int contact_frames = 0;                     ///< frames with at least one contact
  float max_kept_gap = 0;    ///< largest mean copy-pose gap kept, share of the height
  float min_dropped_gap = 0; ///< smallest mean copy-pose gap dropped (0 when none)
  float max_dropped_gap = 0;
  std::vector<std::string> dropped_names; ///< "LeftHand-LeftUpLeg", once each
  /// Per frame, per contact of ContactAnalysis::self[f] (same order): the mean copy-pose gap of
  /// its pairs (after sliding, when slid) as a share of the height, beyond the source's own gap
  /// when the source is given (ReachGateSource), whether it is enforced, and whether it was slid.
  std::vector<std::vector<float>> gap_share;
  std::vector<std::vector<bool>> enforced;
  std::vector<std::vector<bool>> was_slid;
  std::vector<std::vector<std::vector<TargetPair>>> contact_pairs; ///< its pairs (slid or not)
};

/// The per-frame target pairs of `a` through `corr`, out-of-reach contacts slid or left out (the
/// file comment), judged in `copy_poses` (one per frame of `a`) on `target_rig` (with canonical
/// skinning). Throws tactile::Error when the sizes do not match.
ReachGateResult reachable_target_pairs(const ContactAnalysis& a, const std::vector<uint32_t>& corr,
                                       const CanonRig& target_rig,
                                       const std::vector<CanonPose>& copy_poses,
                                       const ReachGateSettings& s = {},
                                       const ReachGateSource& source = {});

/// The warnings of a result: one sentence for the slid contacts, one for the ones not enforced
/// (none when every contact was kept as transferred).
std::vector<std::string> describe_reach_gate(const ReachGateResult& r,
                                             const std::string& target_path, float target_height);

} // namespace tactile
