// Screen-space layout of the labels that float over the characters: each character's labels
// (its name, then its figures) form a group anchored above its head, and two groups must not
// cover each other when the characters come close on screen (a walk passing by, a wide name).
// Groups that overlap are moved up, the lower one staying above its head: processed from the
// lowest on screen up, each group rises just above every group already placed that it would
// cover horizontally. A group that would run past the view's left or right edge (a character
// near the edge, or a view narrowed by the viewer's panels) slides sideways into it first.
// A grid cell's corner lines (its figures, "pen 0.0202  contact err 0.0827") that are wider
// than a narrow cell are broken at their double spaces (wrap_label_line).
// Pure geometry on pixel boxes (y grows downwards), no GL.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace tactile::render {

struct LabelBox {
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0; ///< pixels, y0 above y1
  int group = 0;                        ///< the labels of one group move together
};

/// The vertical shift (<= 0: upwards, pixels) of each group 0..groups-1 that leaves at least
/// `gap` pixels between groups that overlap horizontally. Boxes of a group outside 0..groups-1
/// are ignored.
std::vector<float> separate_label_groups(const std::vector<LabelBox>& boxes, int groups, float gap);

/// The horizontal shift (pixels) of each group 0..groups-1 that keeps its boxes inside
/// [margin, width - margin]: 0 for a group already inside; a group wider than that span starts
/// at `margin`. Boxes of a group outside 0..groups-1 are ignored.
std::vector<float> keep_label_groups_inside(const std::vector<LabelBox>& boxes, int groups,
                                            float width, float margin);

/// `text` broken into lines no wider than `max_width` (by `width_of`) at its item separators
/// (two spaces): items are joined greedily, two spaces apart. An item wider than max_width on
/// its own stays whole on its line; a text that fits (or has no separator) is one line.
std::vector<std::string> wrap_label_line(const std::string& text, float max_width,
                                         const std::function<float(const std::string&)>& width_of);

} // namespace tactile::render
