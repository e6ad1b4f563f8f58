// Foot contacts with the ground (section 3.4 of the paper), for the source motion (the E_foot
// constraints) and for a retargeted motion (the foot-contact accuracy metric).
//
// Four joints: left heel, left toe, right heel, right toe. The heel is the canonical Foot joint,
// the toe the canonical ToeBase joint (the Foot joint when the skeleton has no toe). Per frame:
//  - toe contact when its height above the ground is <= 3 cm AND its displacement from the
//    previous frame is <= 1 cm;
//  - heel contact when its displacement from the previous frame is <= 1 cm (no height test: the
//    paper's high-heel captures made heel heights unreliable);
// all at 180 cm scale: distances are multiplied by h / 1.8 (h = character height, any unit).
// Height above the ground: joint y minus the ground (CanonRig::ground, the rest pose's lowest
// point) minus the joint's own rest height over that ground (CanonRig::toe_height), since a toe
// JOINT sits inside the foot, a few cm above the floor, when the toe rests on it.
// Displacement: the 3D distance between the joint's world positions at frames f-1 and f (frame
// 0 uses frames 0 and 1). Frame rate: the paper's threshold is per frame of its data (Mixamo,
// 30 fps), so the per-frame threshold is scaled to the clip's rate: 1 cm * (30 / fps) per frame,
// i.e. a speed of 30 cm/s at any fps. Set reference_fps = 0 to apply 1 cm per frame at the
// clip's own rate.
// Then a 5-frame sliding window fills false negatives: frame f is set when more than half of
// the frames of the window centred on f (clipped at the ends) are in contact in the raw flags;
// the fill only adds contacts (the paper: "fills in contacts"), it never removes one. The
// window is 5 frames at reference_fps, i.e. 1/6 s: at the clip's rate it spans the same time
// (9 frames at 60 fps, 17 at 120; fill_window_frames), so a 120 fps capture's one-sample
// jitter is not the only gap it fills.
#pragma once

#include "engine/core/model.h"
#include "retarget/canon/canon_rig.h"

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace tactile {

enum class FootJoint : int { LeftHeel = 0, LeftToe, RightHeel, RightToe };
constexpr int kFootJoints = 4;
/// "left_heel", "left_toe", "right_heel", "right_toe".
const char* foot_joint_name(int j);

struct FootContactSettings {
  float reference_height = 1.8f; ///< height at which the distances below are given
  float toe_height = 0.03f;      ///< toe contact height limit
  float displacement = 0.01f;    ///< per-frame displacement limit (at reference_fps)
  float reference_fps = 30.0f;   ///< frame rate of the displacement limit; 0 = the clip's own
  int window = 5;        ///< fill window length in frames at reference_fps (odd, >= 1; 1 = off)
  void validate() const; ///< throws tactile::Error on bad values
};

/// Per frame, per FootJoint: in contact (after the window fill).
struct FootContacts {
  std::vector<std::array<uint8_t, kFootJoints>> flags;
  int frames() const { return int(flags.size()); }
  bool contact(int f, FootJoint j) const { return flags[f][int(j)] != 0; }
};

/// What the detector needs to know about the character.
struct FootRig {
  float height = 1.8f;                                    ///< character height
  float ground = 0;                                       ///< ground y
  std::array<float, kFootJoints> rest_height{0, 0, 0, 0}; ///< joint rest heights over ground
  std::array<int, kFootJoints> joint{-1, -1, -1, -1};     ///< skeleton joints (heel = Foot, toe)
};
/// From a canonical rig (toe = ToeBase, or Foot when missing). Throws tactile::Error when a
/// Foot joint is missing.
FootRig foot_rig(const CanonRig& rig);

/// Core detector on joint world positions: positions[f][j] for the 4 FootJoints at `fps`.
FootContacts detect_foot_contacts(std::span<const std::array<Vec3, kFootJoints>> positions,
                                  float fps, const FootRig& rig,
                                  const FootContactSettings& settings = {});

/// On a motion of the rig's skeleton (FK of the whole clip). Throws tactile::Error when the
/// motion does not fit the skeleton.
FootContacts detect_foot_contacts(const Skeleton& s, const CanonRig& rig, const Motion& m,
                                  const FootContactSettings& settings = {});

/// The fill window in frames at `fps`: `window` at reference_fps scaled to the same time (its
/// half-width rounded), odd; `window` itself when reference_fps is 0 or the fill is off.
int fill_window_frames(const FootContactSettings& settings, float fps);

/// The sliding-window majority fill on one joint's flags (see the file comment), in place.
void window_fill(std::vector<uint8_t>& flags, int window);

} // namespace tactile
