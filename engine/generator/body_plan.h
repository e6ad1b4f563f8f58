// The plan of a procedural character before meshing: a skeleton in its T-pose and the implicit
// body (segments of primitives, each owned by a joint) laid around it.
//
// Canonical plans use the 22 canonical joints of engine/humanoid (names exactly as kCanonName),
// optionally followed by 15 finger joints per hand (LeftHandThumb1..3, LeftHandIndex1..3,
// LeftHandMiddle1..3, LeftHandRing1..3, LeftHandPinky1..3, then the right hand). Conventions:
// metres, +Y up, facing +Z, the character's left is +X; T-pose with palms down and thumbs
// forward; rest rotations are identity, so local rotations are world rotations relative to the
// T-pose; soles at y = 0.
#pragma once

#include "engine/core/model.h"
#include "engine/generator/body_params.h"
#include "engine/generator/implicit.h"

#include "engine/humanoid/humanoid.h"

#include <array>
#include <string>

namespace tactile::gen {

struct BodyPlan {
  std::string name;
  Skeleton skeleton;
  BodyField field;
  /// Smallest feature the mesh must resolve (metres): bounds the marching grid spacing.
  float feature_size = 0.01f;
};

/// Finger joint names of one side ("Left" or "Right"): Thumb1..3, Index1..3, ... Pinky1..3.
std::vector<std::string> finger_joint_names(const std::string& side);

/// Lays out the canonical skeleton and body for the parameters (validated first; throws
/// tactile::Error on bad parameters).
BodyPlan plan_canonical_body(const BodyParams& params, bool fingers);

/// Where the body goes, in "raw" units (an average adult of 1.75 m: girths and offsets of the
/// primitives are in these units), soles at y = 0, the hip joints' midpoint at x = z = 0.
/// `scale` turns raw units into metres. The canonical plan computes it from the parameters;
/// a plan around a given skeleton fills it from that skeleton's T-pose.
struct BodyLayout {
  std::array<Vec3, kCanonCount> joints; ///< canonical joint positions (all 22 filled)
  float legs = 0;                       ///< hip joint height
  float torso = 0;                      ///< hip joint to neck base
  float hip_x = 0, shoulder_x = 0, shoulder_y = 0;
  float forearm_length = 0, forearm_bulge = 0; ///< forearm and its muscle ellipsoid length
  Vec3 clavicle_end[2];                        ///< outer end of each clavicle (left, right)
  /// Vertical stretch of the torso's ellipsoids (1 in canonical layouts; a skeleton's torso
  /// longer than its parameters' stretches them so they still overlap).
  float torso_stretch = 1;
  float scale = 1;
};

/// The canonical layout of the parameters (not validated).
BodyLayout canonical_layout(const BodyParams& params);

/// Adds the body's segments and primitives (raw units) to `field`; primitives of canonical
/// joint c are owned by skeleton joint owner[c]. With `skeleton` and `joints` (raw positions,
/// one per skeleton joint) given, 15 finger joints per hand are appended to both and the hands
/// get fingers; otherwise mitten hands.
void add_body_field(const BodyParams& params, const BodyLayout& layout,
                    const std::array<int, kCanonCount>& owner, BodyField& field,
                    Skeleton* skeleton = nullptr, std::vector<Vec3>* joints = nullptr);

/// Scales every length of the field (primitives, blend radii) by s.
void scale_body_field(BodyField& field, float s);

} // namespace tactile::gen
