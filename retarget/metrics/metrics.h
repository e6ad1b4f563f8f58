// The evaluation metrics (the columns of Table 1 of the paper, plus a penetration rate), for any
// (source character, source motion, target character, retargeted motion).
//
//  penetration       E_int of Eq. 4 (retarget/penetration/cone_field.h) on the posed target
//                    mesh with its vertices divided by the target height, colliding triangle
//                    pairs from the collision BVH, geodesic weights of Eq. 5 (settings);
//                    per frame, then the mean over frames. Pairs that intersect in the bind
//                    pose and pairs of bones at most 2 apart are not counted (the optimiser's
//                    rule, penetration_pairs.h): the figure is what the motion causes, 0 for
//                    the bind pose of any character, however its pieces overlap.
//  contact_error     the source self-contacts (contact_analysis.h) transferred to the target
//                    through the vertex correspondence, contacts out of reach for the target's
//                    proportions slid to the nearest point of the same part as retargeting
//                    slides them (reach_gate.h); per contact frame the mean distance
//                    between the target vertex pairs, divided by the target height; the mean
//                    over frames that have contacts (NaN, JSON null, when there are none).
//                    contact_error_squared is the same with squared distances (the "MSE").
//  foot_accuracy     foot contacts (foot_contacts.h) detected on the retargeted motion (target
//                    rig and height) against those of the source motion: the share of agreeing
//                    (frame, joint) flags over the 4 joints (heels and toes) and all frames.
//  position_error    NKN's global position error: mean over frames and the canonical joints
//                    present on the target of ||p - p_ref||^2 / h, h = CanonRig::nkn_height of
//                    the target, p the canonical joint positions of the result, p_ref those of
//                    the reference motion, both by canonical FK. The reference is the case's
//                    ground truth when one is given (MetricsCase::reference: the same motion
//                    authored on the target itself, as the paper's Mixamo ground truth; the
//                    generator makes one for every bundled target), else the `copy` motion
//                    (copy_canon_poses of the source poses: same rotations, hips displacement
//                    scaled by the leg ratio).
//  penetration_rate  retarget/metrics/penetration_rate.h, per frame, mean over frames.
//  penetration_by_parts  the penetration split by the pair of parts whose triangles collide
//                    (each triangle's dominant canonical joint, penetration_pairs.h; "static"
//                    for triangles no canonical joint moves): says where the figure comes
//                    from (the forearms in the belly, a hand in the thigh).
//
// Frames: when the result's frame rate differs from the source's, the result is resampled to
// the source rate; then source and result must have the same frame count (one frame of slack:
// the shorter count is used). All distances are in file units before normalisation.
#pragma once

#include "engine/core/model.h"
#include "engine/core/progress.h"
#include "retarget/canon/canon_rig.h"
#include "retarget/contacts/contact_analysis.h"
#include "retarget/contacts/reach_gate.h"

#include <nlohmann/json.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace tactile {

struct MetricsSettings {
  double sigma = 0.5;             ///< cone field parameter, in height-normalised units
  bool geodesic = true;           ///< geodesic pair weights (Eq. 5)
  float geodesic_strength = 1.0f; ///< w = (1 - s) + s * w_geodesic
  int geodesic_landmarks = 512;   ///< GeodesicTableOptions::landmarks
  float rate_margin = 0.05f;      ///< PenetrationRate attachment band, fraction of height
  /// Penetration pair rule (penetration_pairs.h, the optimiser's): owners at most this many
  /// bones apart are not tested (-1: every pair).
  int skip_adjacent_hops = 2;
  /// Drop pairs intersecting in the target's bind pose, and leave out of the penetration rate
  /// the limb vertices already behind the body there (penetration_rate.h).
  bool ignore_rest_intersections = true;
  ContactSettings contacts; ///< self-contact detection (source) and foot contacts (both)
  CorrespondenceSettings correspondence;
};

/// Inputs, all borrowed. contacts / correspondence may be null (then computed here).
struct MetricsCase {
  const Character* source = nullptr;
  const CanonRig* source_rig = nullptr; ///< build_source_rig(source, map, source_motion)
  const Motion* source_motion = nullptr;
  const Character* target = nullptr;
  const CanonRig* target_rig = nullptr;                  ///< build_canon_rig(target, map)
  const Motion* result = nullptr;                        ///< retargeted motion on target's skeleton
  const ContactAnalysis* contacts = nullptr;             ///< of source_motion on source
  const std::vector<uint32_t>* correspondence = nullptr; ///< source vertex -> target vertex
  /// The reach gate of contacts through correspondence (reach_gate.h, with the source's side),
  /// when the caller has it (the Retargeter): its `measured` pairs are what contact_error
  /// measures. Null: run here.
  const ReachGateResult* reach = nullptr;
  /// Optional ground truth on the target's skeleton (bind_motion.h), the same clip as
  /// source_motion (resampled to its rate; at least as many frames): position_error is then
  /// measured against it instead of against `copy`.
  const Motion* reference = nullptr;
};

/// One line of Metrics::penetration_by_parts.
struct PartPairPenetration {
  int a = 0, b = 0;       ///< canonical joint indices, a <= b; kCanonCount = static triangles
  double penetration = 0; ///< this pair's share of `penetration` (mean over frames)
};

/// "LeftForeArm", ..., or "static" for kCanonCount.
const char* penetration_part_name(int part);

struct Metrics {
  int frames = 0;
  int contact_frames = 0;
  double penetration = 0;
  double contact_error = 0; ///< NaN when no frame has a contact
  double contact_error_squared = 0;
  double foot_accuracy = 0;
  double position_error = 0;
  bool position_from_reference = false; ///< position_error against MetricsCase::reference
  /// What the reach gate did to the measured contacts (describe_reach_gate): empty when every
  /// contact was measured as transferred.
  std::vector<std::string> contact_notes;
  /// Mean over frames of ||p - p_ref|| (metres, not normalised) per canonical joint; NaN for
  /// joints absent from the target. Says where a position error comes from.
  std::array<double, kCanonCount> position_distance_per_joint{};
  double penetration_rate = 0;
  /// Every part pair with penetration > 0, largest first; the values sum to `penetration`.
  std::vector<PartPairPenetration> penetration_by_parts;
  std::vector<double> penetration_per_frame;
  std::vector<double> contact_error_per_frame; ///< NaN for frames without contacts
  std::vector<double> foot_accuracy_per_frame;
  std::vector<double> position_error_per_frame;
  std::vector<double> penetration_rate_per_frame;
  /// Foot-contact agreement per FootJoint (left heel, left toe, right heel, right toe) and the
  /// flags behind it, per frame: the source's (what the result should do) and the result's.
  std::array<double, kFootJoints> foot_accuracy_per_joint{};
  std::vector<std::array<uint8_t, kFootJoints>> source_feet, result_feet;
};

/// Computes every metric. Throws tactile::Error when a pointer is missing, the target lacks a
/// mesh, the motions do not fit their skeletons, or the frame counts disagree. A source
/// without a mesh (a BVH skeleton) has foot contacts but no self-contacts: contact_error NaN.
/// progress may cancel.
Metrics compute_metrics(const MetricsCase& in, const MetricsSettings& settings = {},
                        const ProgressFn& progress = {});

/// Convenience: maps both skeletons (map_humanoid) and builds the rigs, then as above.
Metrics compute_metrics(const Character& source, const Motion& source_motion,
                        const Character& target, const Motion& result,
                        const MetricsSettings& settings = {},
                        const ContactAnalysis* contacts = nullptr, const ProgressFn& progress = {});

/// Keys: penetration, contact_error, contact_error_squared, foot_accuracy, position_error,
/// position_reference ("reference" or "copy"), position_distance_per_joint (canonical joint
/// name -> metres), penetration_rate, frames, contact_frames, foot_accuracy_per_joint
/// (foot_joint_name -> share), foot_contacts: {joints: the 4 names, source, result: per frame 4
/// flags 0/1}, and per_frame: {penetration, contact_error, foot_accuracy, position_error,
/// penetration_rate} arrays (NaN as null).
nlohmann::json metrics_to_json(const Metrics& m);

} // namespace tactile
