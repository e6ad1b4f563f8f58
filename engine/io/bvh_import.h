// BVH import: a .bvh file becomes an Asset holding a Character with an empty mesh and one
// Motion, in Tactile's conventions (metres, +Y up, unit quaternions). The syntax is handled by
// bvh_parse.h; this module decides what the numbers mean. The decisions, in order:
//
// Skeleton. One Tactile joint per ROOT/JOINT, in file order. Rest pose = all rotations zero with
// the OFFSETs as translations (BVH has no rest rotations), so the rest pose is whatever the
// writer's zero pose is: a T-pose for the cgspeed files, arms down for 3dsMax-friendly files,
// and not a human pose at all for the iClone CC_Base files (their offsets are bone-local).
//
// End Sites. An End Site with a non-zero OFFSET becomes a leaf joint named "<parent>_End"
// (made unique with a "_2", "_3"... suffix if taken) whose rotation is identity in every frame,
// so head-top, toe-tip and finger-tip positions are known. An End Site with a zero OFFSET
// carries no information and is dropped. save_bvh writes "_End" leaves back as End Sites
// (see bvh_export.h).
//
// Rotations. The rotation channels of a joint compose in the order they are listed (intrinsic):
// "Zrotation Xrotation Yrotation" is R = Rz * Rx * Ry; angles in degrees.
//
// Translations. local = T(t) * R, with t = OFFSET for joints without position channels. With
// position channels there are two conventions in the wild:
//  - absolute: the channels are the local translation (OFFSET is only the rest pose), as
//    Blender's BVH exporter writes and its importer reads;
//  - offset + channels: the channels add to the OFFSET, as the iClone CC_Base files need.
//  They agree when the OFFSET is zero. Otherwise both are tried for the roots and the one whose
//  floor is nearer to y = 0 wins; the floor is the lowest non-root joint per frame, its 5 %
//  quantile over the whole clip (the feet touch the floor at some point; the first frames alone
//  are not enough: cmu_001_14 starts with its feet 1.7 m above the floor it reaches later,
//  cmu_003_01 0.4 m above it; a few glitched frames do not count: cmu_16_36 dips 10 cm under its
//  floor at frame 1; under 20 frames the lowest of all). The choice goes into
//  Asset::warnings with both floor heights. For other joints with position channels, "absolute" is
//  taken when the channel values stay nearer to the OFFSET than to zero. Missing position axes
//  (e.g. only Yposition) keep the OFFSET's value.
//
// Rest height. A root with a zero OFFSET and position channels (the cgspeed CMU files) gives a
// rest pose with the hips at the origin and the feet a leg length below the floor the clip
// stands on. Everything that measures the motion from its rest pose (the hips' height over the
// ground, foot contacts, the copy's hips) then sees the figure floating a leg length up. So when
// the rest pose is upright (its vertical extent is at least half the figure's) and its lowest
// joint misses the clip's floor (as above) by more
// than a tenth of the figure's height, the roots' rest translation is moved up or down to stand
// on that floor, with a warning. The motion's channels are not changed.
//
// Units. LoadOptions::bvh_scale (metres per file unit) when > 0. Otherwise: the figure's joint
// extent (all joints and End Sites, max - min along each axis) is measured on up to 64 frames
// spread over the clip and the largest vertical value is taken (the tallest pose: a standing
// person, not a crouch), or the largest along any axis (non-root joints) when the figure lies
// ("Up axis" below: a clip whose root lays a Y-up skeleton along Z); the candidate unit
// among millimetre, centimetre, inch, CMU unit (1/0.45 inch = 0.05644 m, the cgspeed
// 3dsMax-friendly files) and metre that brings this extent nearest to 1.6 m (in ratio) is chosen.
// The unit and the extent go into Asset::warnings. Adults of 1.0-2.5 m come out right in cm files;
// a cm file of a 0.9 m child would be read as inches.
//
// First frame. Mocap conversions often start with a T-pose reference frame (the cgspeed Daz
// files). It is kept as frame 0 (dropping frames would shift every time); when frame 0 has a
// horizontal joint span of at least 0.8 x its height and differs clearly from frame 1 (or the
// clip has one frame), a warning says so, so callers can skip it.
//
// Frame rate: fps = 1 / Frame Time, snapped to the nearest integer when the Frame Time is that
// integer's period to within 1e-5 s (0.016667 -> 60, 0.0083333 -> 120; 29.97 stays).
//
// Up axis: BVH is +Y up by convention. A file whose figure stands along another axis (Blender's
// BVH export writes its Z-up world; 3ds Max and MotionBuilder exports can be Z-up too) is turned
// upright: the humanoid map of the file's names and hierarchy (engine/humanoid) gives the head
// and the feet, and when the head is over the feet along another axis than +Y (the median of
// the head-minus-feet vector over up to 64 frames, one axis carrying at least 70 % of it) every
// offset, translation and rotation is turned to bring the up axis to +Y (+Z: -90 degrees about
// X, so Blender's -Y forward becomes +Z), with a warning. The up axis is the rest pose's when
// that is another axis line than the motion's (a Z-up file's clip lying down), else the
// motion's (on the same line the motion's sign wins: the iClone CC_Base rests point the other
// way along Z). A rest pose standing along +Y with such a motion is a clip lying down, kept
// (with a warning). The motion decides, not the rest: the
// iClone CC_Base rests lie along Z while their motion stands along Y; a prop joint far out (a
// camera bone) does not move the head. Without a head and a foot to judge by, nothing is turned;
// when the figure's vertical extent is then less than half its Z extent on the tallest frame, a
// warning says the file may be Z-up. The joints' position-channel conventions are decided before,
// the units after (both measure the figure).
#pragma once

#include "engine/io/io.h"

#include <string>
#include <string_view>

namespace tactile {

/// load_bvh on text in memory; `path` names the source in messages and gives the clip name (its
/// stem). Throws tactile::Error(path, problem) on malformed input.
Asset load_bvh_text(std::string_view text, const std::string& path,
                    const LoadOptions& options = {});

} // namespace tactile
