// Bones hidden by scale in a source clip. glTF clips often scale a bone to 0 to hide a part;
// such a frame has no rotation to read from its world matrices (the copy turned upside down)
// and its joints collapse onto one point, which would drive foot contacts and end-effector
// targets. Retargeting transfers rotations and the root path only, so the Retargeter and the
// CLI read a joint whose scale collapses (below `kCollapsedScale` of its rest scale) at its
// rest scale in those frames, and say so in a warning. Ordinary scale animation (squash and
// stretch) is read as authored: the source's joints are where the clip puts them.
#pragma once

#include "engine/core/model.h"

#include <string>
#include <vector>

namespace tactile {

/// A joint's scale below this fraction of its rest scale (smallest animated component against
/// the rest's largest) counts as hiding the part.
inline constexpr float kCollapsedScale = 0.1f;

struct CollapsedScales {
  std::vector<int> joints; ///< joints collapsed in at least one frame
  int frames = 0;          ///< frames where at least one joint is
  bool any() const { return !joints.empty(); }
};

/// Joints whose animated scale falls below `below` of the rest scale, and in how many frames.
CollapsedScales find_collapsed_scales(const Skeleton& s, const Motion& m,
                                      float below = kCollapsedScale);

/// The motion with each collapsed joint's scale set to its rest scale in the frames where it
/// collapses; everything else (rotations, translations, other scales) kept.
Motion restore_collapsed_scales(const Skeleton& s, const Motion& m, float below = kCollapsedScale);

/// One sentence for a warning: which joints (up to four by name), in how many frames, and
/// that those frames are read at rest scale.
std::string describe(const Skeleton& s, const Motion& m, const CollapsedScales& c);

/// What the Retargeter and the CLI do with a source clip: restore_collapsed_scales when some
/// joint collapses, with the warning "PATH: describe(...)" appended to `warnings`; else the
/// clip as is.
Motion read_without_collapsed_scales(const Skeleton& s, const Motion& m, const std::string& path,
                                     std::vector<std::string>& warnings);

} // namespace tactile
