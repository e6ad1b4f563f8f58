// From a Retargeter and its results to what the renderer paints, for the viewer: per-frame
// overlays of the source (its self-contacts and foot contacts) and of a result on the target
// (the transferred contact pairs with the same colour ids, penetrating triangles, feet in
// contact), the foot vertex sets of a character, and the metric lines of a result.
// Colour ids: one per contact kind (hand, other part), numbered in order of first appearance by
// a ContactKinds shared by every character of the view, so one contact has one colour on all.
#pragma once

#include "engine/core/model.h"
#include "engine/render/colors.h"
#include "retarget/pipeline/retargeter.h"

#include <array>
#include <map>
#include <string>
#include <vector>

namespace tactile::viewer {

/// Contact kind (hand joint, other joint) -> colour id, stable for a session.
class ContactKinds {
public:
  int id(int hand, int other);

private:
  std::map<std::pair<int, int>, int> ids_;
};

/// Vertices weighted >= 0.5 to Foot + ToeBase of each side (left, right); empty without skin.
std::array<std::vector<int>, 2> foot_vertex_sets(const Character& c, const HumanoidMap& map);

/// Per source frame: self-contact pairs and foot contacts of the Retargeter's analysis.
std::vector<render::FrameOverlay> source_overlays(const Retargeter& rt, ContactKinds& kinds);

/// Per result frame: transferred target pairs (same ids as the source's), the result's
/// penetrating triangles, and foot contacts detected on the result (none, with a warning
/// appended to `warnings`, when the target's feet cannot be found).
std::vector<render::FrameOverlay> target_overlays(const Retargeter& rt, const RetargetResult& r,
                                                  ContactKinds& kinds,
                                                  std::vector<std::string>* warnings = nullptr);

/// The two metric lines drawn under a result's label ("pen ... contact err ...", ...).
std::vector<std::string> metric_lines(const Metrics& m);

} // namespace tactile::viewer
