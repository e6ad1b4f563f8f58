// Transferred self-contacts the target cannot reach: the source's contacts are kept on the target
// through the vertex correspondence (section 3.4), which assumes comparable proportions. When
// they differ a lot (a chibi character's huge gloved hands touch its thighs; the realistic
// target's hands hang 40 cm above the matching thigh point), reaching the contact means bending
// the whole body over, and E_j2j (a squared distance, lambda 1000) outweighs every other term.
// A contact is not enforced in a frame when its transferred pairs are, on average, farther
// apart in the copy pose (the source's rotations on the target) than a share of the target's
// height; the contact metric still counts every transferred pair. The copy pose carries the
// source's rotations only, as retargeting does: a contact the source makes by translating a
// limb joint is judged without that translation.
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
};

struct ReachGateResult {
  std::vector<std::vector<TargetPair>> pairs; ///< per frame: the pairs of the kept contacts
  int dropped = 0;                            ///< (frame, contact) instances not enforced
  int contacts = 0;                           ///< (frame, contact) instances in all
  int dropped_frames = 0;                     ///< frames with at least one contact not enforced
  int contact_frames = 0;                     ///< frames with at least one contact
  float max_kept_gap = 0;    ///< largest mean copy-pose gap kept, share of the height
  float min_dropped_gap = 0; ///< smallest mean copy-pose gap dropped (0 when none)
  float max_dropped_gap = 0;
  std::vector<std::string> dropped_names; ///< "LeftHand-LeftUpLeg", once each
  /// Per frame, per contact of ContactAnalysis::self[f] (same order): the mean copy-pose gap of
  /// its transferred pairs as a share of the height, and whether it is enforced.
  std::vector<std::vector<float>> gap_share;
  std::vector<std::vector<bool>> enforced;
};

/// The per-frame target pairs of `a` through `corr`, without the contacts that are out of reach
/// in `copy_poses` (one per frame of `a`) on `target_rig` (with canonical skinning). Throws
/// tactile::Error when the sizes do not match.
ReachGateResult reachable_target_pairs(const ContactAnalysis& a, const std::vector<uint32_t>& corr,
                                       const CanonRig& target_rig,
                                       const std::vector<CanonPose>& copy_poses,
                                       const ReachGateSettings& s = {});

/// The warning sentence of a result with dropped contacts (empty when none was dropped).
std::string describe_dropped_contacts(const ReachGateResult& r, const std::string& target_path,
                                      float target_height);

} // namespace tactile
