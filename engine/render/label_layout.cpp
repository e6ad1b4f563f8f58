#include "engine/render/label_layout.h"

#include <algorithm>
#include <limits>
#include <numeric>

namespace tactile::render {

std::vector<float> separate_label_groups(const std::vector<LabelBox>& boxes, int groups,
                                         float gap) {
  std::vector<float> dy(size_t(std::max(groups, 0)), 0.0f);
  if (groups <= 1) return dy;
  // Each group's bounding box.
  constexpr float inf = std::numeric_limits<float>::infinity();
  std::vector<LabelBox> g(size_t(groups), LabelBox{inf, inf, -inf, -inf, 0});
  std::vector<bool> present(size_t(groups), false);
  for (const LabelBox& b : boxes) {
    if (b.group < 0 || b.group >= groups) continue;
    LabelBox& u = g[size_t(b.group)];
    u.x0 = std::min(u.x0, b.x0);
    u.y0 = std::min(u.y0, b.y0);
    u.x1 = std::max(u.x1, b.x1);
    u.y1 = std::max(u.y1, b.y1);
    present[size_t(b.group)] = true;
  }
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
  constexpr float inf = std::numeric_limits<float>::infinity();
  std::vector<float> lo(size_t(std::max(groups, 0)), inf), hi(lo.size(), -inf);
  for (const LabelBox& b : boxes) {
    if (b.group < 0 || b.group >= groups) continue;
    lo[size_t(b.group)] = std::min(lo[size_t(b.group)], b.x0);
    hi[size_t(b.group)] = std::max(hi[size_t(b.group)], b.x1);
  }
  std::vector<float> dx(lo.size(), 0.0f);
  const float left = margin, right = width - margin;
  for (size_t i = 0; i < lo.size(); ++i) {
    if (lo[i] > hi[i]) continue; // no boxes
    if (hi[i] - lo[i] > right - left || lo[i] < left)
      dx[i] = left - lo[i];
    else if (hi[i] > right)
      dx[i] = right - hi[i];
  }
  return dx;
}

} // namespace tactile::render
