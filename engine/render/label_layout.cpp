#include "engine/render/label_layout.h"

#include <algorithm>
#include <limits>
#include <numeric>

namespace tactile::render {
namespace {

// Each group's bounding box (x0 > x1 for a group without boxes); `present` marks the others.
std::vector<LabelBox> group_bounds(const std::vector<LabelBox>& boxes, int groups,
                                   std::vector<bool>& present) {
  constexpr float inf = std::numeric_limits<float>::infinity();
  std::vector<LabelBox> g(size_t(std::max(groups, 0)), LabelBox{inf, inf, -inf, -inf, 0});
  present.assign(g.size(), false);
  for (const LabelBox& b : boxes) {
    if (b.group < 0 || b.group >= groups) continue;
    LabelBox& u = g[size_t(b.group)];
    u.x0 = std::min(u.x0, b.x0);
    u.y0 = std::min(u.y0, b.y0);
    u.x1 = std::max(u.x1, b.x1);
    u.y1 = std::max(u.y1, b.y1);
    present[size_t(b.group)] = true;
  }
  return g;
}

} // namespace

std::vector<float> separate_label_groups(const std::vector<LabelBox>& boxes, int groups,
                                         float gap) {
  std::vector<float> dy(size_t(std::max(groups, 0)), 0.0f);
  if (groups <= 1) return dy;
  std::vector<bool> present;
  std::vector<LabelBox> g = group_bounds(boxes, groups, present);
  std::vector<int> order(static_cast<size_t>(groups));
  std::iota(order.begin(), order.end(), 0);
  // Lowest on screen (largest bottom) first; ties by index, so the layout is stable.
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return g[size_t(a)].y1 > g[size_t(b)].y1; });
  std::vector<int> placed;
  for (int i : order) {
    if (!present[size_t(i)]) continue;
    LabelBox b = g[size_t(i)];
    // Rise above every placed group it covers horizontally and vertically; each rise can make
    // it meet another placed group, so repeat until it meets none (at most once per group).
    for (size_t pass = 0; pass <= placed.size(); ++pass) {
      bool moved = false;
      for (int j : placed) {
        const LabelBox& p = g[size_t(j)];
        const bool across = b.x0 < p.x1 + gap && p.x0 < b.x1 + gap;
        const bool down = b.y0 < p.y1 + gap && p.y0 < b.y1 + gap;
        if (!across || !down) continue;
        const float rise = b.y1 - (p.y0 - gap);
        b.y0 -= rise;
        b.y1 -= rise;
        dy[size_t(i)] -= rise;
        moved = true;
      }
      if (!moved) break;
    }
    g[size_t(i)] = b;
    placed.push_back(i);
  }
  return dy;
}

std::vector<float> keep_label_groups_inside(const std::vector<LabelBox>& boxes, int groups,
                                            float width, float margin) {
  std::vector<bool> present;
  const std::vector<LabelBox> g = group_bounds(boxes, groups, present);
  std::vector<float> dx(g.size(), 0.0f);
  const float left = margin, right = width - margin;
  for (size_t i = 0; i < g.size(); ++i) {
    if (!present[i]) continue;
    if (g[i].x1 - g[i].x0 > right - left || g[i].x0 < left)
      dx[i] = left - g[i].x0;
    else if (g[i].x1 > right)
      dx[i] = right - g[i].x1;
  }
  return dx;
}

std::vector<std::string> wrap_label_line(const std::string& text, float max_width,
                                         const std::function<float(const std::string&)>& width_of) {
  if (width_of(text) <= max_width) return {text};
  std::vector<std::string> items;
  for (size_t at = 0;;) {
    size_t sep = text.find("  ", at);
    std::string item = text.substr(at, sep == std::string::npos ? std::string::npos : sep - at);
    if (!item.empty()) items.push_back(item);
    if (sep == std::string::npos) break;
    at = text.find_first_not_of(' ', sep);
    if (at == std::string::npos) break;
  }
  if (items.size() < 2) return {text};
  std::vector<std::string> lines{items[0]};
  for (size_t i = 1; i < items.size(); ++i) {
    std::string joined = lines.back() + "  " + items[i];
    if (width_of(joined) <= max_width)
      lines.back() = std::move(joined);
    else
      lines.push_back(items[i]);
  }
  return lines;
}

} // namespace tactile::render
