// The labels over the characters do not cover each other (engine/render/label_layout.h).
#include "engine/render/label_layout.h"

#include <catch2/catch.hpp>

using namespace tactile::render;

TEST_CASE("label groups that overlap rise above each other; apart ones stay", "[render]") {
  // Group 0: a name and a figures line over one character; group 1 over a taller one beside it,
  // covering group 0's right half; group 2 far to the right.
  const std::vector<LabelBox> boxes = {
      {100, 200, 300, 220, 0}, {110, 222, 290, 238, 0}, // bottom 238: the lowest
      {200, 190, 400, 210, 1}, {210, 212, 390, 228, 1}, // bottom 228, overlaps group 0
      {600, 150, 700, 170, 2},                          // apart
  };
  const auto dy = separate_label_groups(boxes, 3, 2.0f);
  REQUIRE(dy.size() == 3);
  CHECK(dy[0] == 0.0f);                                // the lowest stays over its head
  CHECK(dy[1] == Approx(-(228.0f - (200.0f - 2.0f)))); // its bottom 2 px over group 0's top
  CHECK(dy[2] == 0.0f);

  // A third group covering both rises above the higher of them.
  std::vector<LabelBox> three = boxes;
  three.push_back({150, 205, 350, 225, 3});
  const auto d3 = separate_label_groups(three, 4, 2.0f);
  const float top1 = 190.0f + d3[1];
  CHECK(d3[3] == Approx(-(225.0f - (top1 - 2.0f))));
  // No two groups that share columns overlap afterwards.
  for (int a = 0; a < 4; ++a)
    for (int b = a + 1; b < 4; ++b) {
      if (a == 2 || b == 2) continue;
      float ay0 = 1e9f, ay1 = -1e9f, by0 = 1e9f, by1 = -1e9f;
      for (const LabelBox& x : three) {
        if (x.group == a)
          ay0 = std::min(ay0, x.y0 + d3[size_t(a)]), ay1 = std::max(ay1, x.y1 + d3[size_t(a)]);
        if (x.group == b)
          by0 = std::min(by0, x.y0 + d3[size_t(b)]), by1 = std::max(by1, x.y1 + d3[size_t(b)]);
      }
      CHECK((ay1 <= by0 || by1 <= ay0));
    }

  // Side by side with a gap, or a single group: nothing moves.
  const auto apart = separate_label_groups({{0, 0, 100, 20, 0}, {110, 0, 200, 20, 1}}, 2, 2.0f);
  CHECK(apart == std::vector<float>{0.0f, 0.0f});
  CHECK(separate_label_groups({{0, 0, 100, 20, 0}}, 1, 2.0f) == std::vector<float>{0.0f});
  CHECK(separate_label_groups({}, 0, 2.0f).empty());
}

TEST_CASE("label groups past the view's edges slide into it", "[render]") {
  // Group 0 runs 40 px past the right edge of an 800 px view, group 1 starts 20 px left of it,
  // group 2 is inside, group 3 is wider than the view.
  const std::vector<LabelBox> boxes = {
      {700, 100, 840, 120, 0}, {720, 122, 820, 138, 0}, {-20, 100, 100, 120, 1},
      {300, 100, 400, 120, 2}, {-100, 50, 1000, 70, 3},
  };
  const auto dx = keep_label_groups_inside(boxes, 4, 800.0f, 4.0f);
  REQUIRE(dx.size() == 4);
  CHECK(dx[0] == Approx(796.0f - 840.0f)); // the group's widest box ends at the margin
  CHECK(dx[1] == Approx(24.0f));
  CHECK(dx[2] == 0.0f);
  CHECK(dx[3] == Approx(104.0f)); // too wide: starts at the left margin
  CHECK(keep_label_groups_inside({}, 0, 800.0f, 4.0f).empty());
}

TEST_CASE("a corner line wider than its cell breaks at its double spaces", "[render]") {
  auto width = [](const std::string& s) { return 10.0f * float(s.size()); }; // 10 px a character
  const std::string line = "pen 0.0202  contact err 0.0827";                 // 30 characters
  CHECK(wrap_label_line(line, 300.0f, width) == std::vector<std::string>{line});
  CHECK(wrap_label_line(line, 200.0f, width) ==
        std::vector<std::string>{"pen 0.0202", "contact err 0.0827"});
  // Items are joined greedily while they fit; one wider than the room stays whole.
  const std::string three = "a 1  b 2  c 3";
  CHECK(wrap_label_line(three, 90.0f, width) == std::vector<std::string>{"a 1  b 2", "c 3"});
  CHECK(wrap_label_line(three, 20.0f, width) == std::vector<std::string>{"a 1", "b 2", "c 3"});
  CHECK(wrap_label_line("no-separator-here", 50.0f, width) ==
        std::vector<std::string>{"no-separator-here"});
  CHECK(wrap_label_line("x 1   y 2", 50.0f, width) == std::vector<std::string>{"x 1", "y 2"});
}
