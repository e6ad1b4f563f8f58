// Bones hidden by scale in a source clip: found per joint and frame, read at rest scale in
// those frames only, described in one warning sentence; squash and stretch is kept.
#include "retarget/canon/scale_animation.h"
#include "tests/support.h"

#include <catch2/catch.hpp>

using namespace tactile;

namespace {

Skeleton chain() {
  Skeleton s;
  s.names = {"Root", "Hips", "Spine"};
  s.parents = {-1, 0, 1};
  s.rest.resize(3);
  s.rest[0].scale = Vec3::Constant(0.01f); // an exporter's centimetre root, never animated
  s.rest[1].translation = Vec3(0, 100, 0);
  s.rest[2].translation = Vec3(0, 10, 0);
  return s;
}

} // namespace

TEST_CASE("collapsed scales: found per joint and frame, read at rest scale, described", "[canon]") {
  const Skeleton s = chain();
  Motion m = Motion::rest_pose(s, 10, 30);
  m.name = "hide";
  m.scales.resize(size_t(m.frames) * m.joints);
  for (int f = 0; f < m.frames; ++f)
    for (int j = 0; j < m.joints; ++j)
      m.scales[size_t(f) * m.joints + j] = s.rest[j].scale;
  Motion unscaled = m;
  unscaled.scales.clear();
  CHECK_FALSE(find_collapsed_scales(s, unscaled).any());
  // The centimetre root is its rest scale, not a collapse; squash and stretch is animation.
  m.scales[size_t(1) * m.joints + 2] = Vec3(1.2f, 0.5f, 1.2f);
  CHECK_FALSE(find_collapsed_scales(s, m).any());

  // The hips hidden in frames 4-6 (0, then 5 %, then flattened on one axis), the spine in 6.
  m.scales[size_t(4) * m.joints + 1] = Vec3::Zero();
  m.scales[size_t(5) * m.joints + 1] = Vec3::Constant(0.05f);
  m.scales[size_t(6) * m.joints + 1] = Vec3(1, 0, 1);
  m.scales[size_t(6) * m.joints + 2] = Vec3::Constant(1e-4f);
  const CollapsedScales c = find_collapsed_scales(s, m);
  CHECK(c.joints == std::vector<int>{1, 2});
  CHECK(c.frames == 3);

  const Motion r = restore_collapsed_scales(s, m);
  CHECK(r.rotations == m.rotations);
  CHECK(r.translations == m.translations);
  for (int f = 0; f < r.frames; ++f)
    for (int j = 0; j < r.joints; ++j) {
      const bool hidden = (j == 1 && f >= 4 && f <= 6) || (j == 2 && f == 6);
      CHECK(r.scale(f, j) == (hidden ? s.rest[j].scale : m.scale(f, j)));
    }
  CHECK(r.scale(1, 2) == Vec3(1.2f, 0.5f, 1.2f)); // the squash is kept
  CHECK_FALSE(find_collapsed_scales(s, r).any());

  const std::string d = describe(s, m, c);
  CHECK_THAT(d, Catch::Contains("'hide'") && Catch::Contains("Hips, Spine") &&
                    Catch::Contains("3 of 10 frames") && Catch::Contains("rest scale"));

  std::vector<std::string> warnings;
  const Motion read = read_without_collapsed_scales(s, m, "clip.glb", warnings);
  REQUIRE(warnings.size() == 1);
  CHECK_THAT(warnings[0], Catch::StartsWith("clip.glb: "));
  CHECK_FALSE(find_collapsed_scales(s, read).any());
  warnings.clear();
  read_without_collapsed_scales(s, r, "clip.glb", warnings);
  CHECK(warnings.empty());
}
