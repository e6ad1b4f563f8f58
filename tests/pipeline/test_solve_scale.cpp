// A character far from any body size is solved at 1.8 m and scaled back
// (retarget/pipeline/solve_scale.h): the same body in centimetres retargets like the original.
#include "engine/core/kinematics.h"
#include "engine/io/io.h"
#include "retarget/pipeline/retargeter.h"
#include "retarget/pipeline/solve_scale.h"
#include "tests/support.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <span>

using namespace tactile;

namespace {

// The skinned mesh of `m`'s frame f (or the bind pose when m is null).
std::vector<Vec3> skinned(const Character& c, const Motion* m, int f) {
  std::vector<Vec3> pos;
  if (m) {
    pose_mesh(c, *m, f, pos, nullptr);
  } else {
    std::vector<Mat4> skinning;
    skinning_matrices(c.skin, c.skeleton.rest_world(), skinning);
    skin_mesh(c.mesh, c.skin, skinning, pos, nullptr);
  }
  return pos;
}

} // namespace

TEST_CASE("solve_scale leaves body sizes alone and brings other units to 1.8 m", "[pipeline]") {
  CHECK(solve_scale(1.8f) == 1.0f);
  CHECK(solve_scale(0.6f) == 1.0f);  // a gnome
  CHECK(solve_scale(2.95f) == 1.0f); // the Quaternius Monk
  CHECK(solve_scale(180.0f) == Approx(0.01f));
  CHECK(solve_scale(0.018f) == Approx(100.0f));
  CHECK(solve_scale(0.0f) == 1.0f);
  CHECK(solve_scale(std::nanf("")) == 1.0f);
}

TEST_CASE("a scaled character skins to the scaled mesh, bind pose and motion", "[pipeline]") {
  const Asset a = load_asset(test::source_path("assets/motions/hands-on-hips.glb"));
  const Character big = scaled_character(a.character, 100.0f);
  const Motion& m = a.clips.front();
  Motion mb = m; // the motion on the scaled skeleton: every translation 100x
  for (Vec3& t : mb.translations)
    t *= 100.0f;
  CHECK(big.height() == Approx(100.0f * a.character.height()).epsilon(1e-4));
  for (int f : {-1, 0, 60}) {
    const auto p = f < 0 ? skinned(a.character, nullptr, 0) : skinned(a.character, &m, f);
    const auto q = f < 0 ? skinned(big, nullptr, 0) : skinned(big, &mb, f);
    REQUIRE(p.size() == q.size());
    float worst = 0;
    for (size_t v = 0; v < p.size(); ++v)
      worst = std::max(worst, (q[v] - 100.0f * p[v]).norm());
    INFO("frame " << f);
    CHECK(worst < 1e-4f * big.height());
  }
}

TEST_CASE("a target 100 times too large retargets like the original", "[pipeline]") {
  // hands-on-hips onto bulky and onto bulky in centimetres (180 units tall): before the solve
  // scale the contacts (metres squared) weighed 10^4 times more on the large one and optimize
  // bent the body to close them (position error 0.136 in its units against 2e-5).
  const Asset src = load_asset(test::source_path("assets/motions/hands-on-hips.glb"));
  const Asset tgt = load_asset(test::source_path("assets/characters/bulky.glb"));
  Character big = scaled_character(tgt.character, 100.0f);
  big.source_path = "bulky in centimetres";
  const Motion& clip = src.clips.front();
  Retargeter a(src.character, clip, tgt.character), b(src.character, clip, big);
  bool warned = false;
  for (const std::string& w : b.warnings())
    warned |= w.find("scaled to 1.8 m") != std::string::npos;
  CHECK(warned);
  RetargetSettings s;
  s.method = Method::Optimize;
  s.iterations = 10;
  RunOptions o;
  o.last = 70; // through the contact's onset (frame 53), before the runs can drift apart
  o.metrics = o.penetrating = false;
  const RetargetResult ra = a.run(s, {}, o), rb = b.run(s, {}, o);
  REQUIRE(ra.poses.size() == rb.poses.size());
  double angle = 0, hips = 0;
  for (size_t f = 0; f < ra.poses.size(); ++f) {
    for (int c = 0; c < kCanonCount; ++c)
      angle = std::max(angle, double(ra.poses[f].local[c].angularDistance(rb.poses[f].local[c])));
    hips = std::max(hips, double((rb.poses[f].hips / 100.0f - ra.poses[f].hips).norm()));
  }
  INFO("largest joint rotation difference " << angle << " rad, hips " << hips << " m");
  // Measured: 0.051 rad and 0.14 mm (the two meshes differ by float rounding, and the
  // colliding pairs with them); solved as it is, the large one: 0.29 rad and 0.72 mm.
  CHECK(angle < 0.12);
  CHECK(hips < 0.0004);
  // The viewer's single-frame solve goes through the same scale and back.
  const CanonPose p = b.solve_frame(s, 20, &rb.poses[19], rb.poses[19],
                                    std::span<const CanonPose>(rb.poses.data(), 20));
  CHECK((p.hips - rb.poses[20].hips).norm() < 1e-3f * (rb.poses[20].hips.norm() + 1.0f));
  // The result is on the large character's skeleton, in its units.
  CHECK(rb.motion.translation(0, 0).norm() > 50.0f * ra.motion.translation(0, 0).norm());
}
