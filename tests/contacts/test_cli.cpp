// `tactile contacts` and `tactile metrics` on files (they run the built binary; skipped when it
// has not been built).
#include "engine/core/files.h"
#include "engine/io/io.h"
#include "retarget/contacts/foot_contacts.h"
#include "tests/contacts/bodies.h"
#include "tests/support.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <filesystem>

using namespace tactile;
using namespace tactile::test;

namespace {

// The cylinder body whose left hand is driven into the chest during frames 10..19: the
// LeftHand joint is translated (a pose no real rig would do, but LBS does not care).
Character pressing_body(Motion& m) {
  CylinderBody b = make_cylinder_body(BodyShape{});
  Character c = b.character;
  c.name = "pressing";
  const Vec3 hand = c.skeleton.rest_world()[ci(Canon::LeftHand)].block<3, 1>(0, 3);
  const Vec3 chest(0.05f, hand.y(), 0.0f);
  m = make_motion(c.skeleton, 30, 30.0f, [&](int f, std::vector<Transform>& l) {
    if (f >= 10 && f < 20) l[ci(Canon::LeftHand)].translation += chest - hand;
  });
  m.name = "press";
  return c;
}

bool have_binary() {
  return std::filesystem::exists(tactile_binary());
}

// The pressing body and its motion, saved as DIR/pressing.glb.
struct Pressing {
  Motion m;
  Character c;
  std::string glb;
  explicit Pressing(const TempDir& dir) : c(pressing_body(m)), glb(dir.file("pressing.glb")) {
    save_glb(glb, c, {m});
  }
};

} // namespace

TEST_CASE("tactile contacts: frames, parts and transferred pairs in the JSON", "[contacts]") {
  if (!have_binary()) TACTILE_SKIP("tactile binary not built: " + tactile_binary());
  TempDir dir;
  const Pressing p(dir);
  const std::string& glb = p.glb;
  const std::string out = dir.file("contacts.json");
  // The target: a thicker body of another tessellation.
  CylinderBody t = make_cylinder_body(BodyShape{1.6f, 1.3f, 0.9f, 1.1f, 10, 14});
  const std::string target = dir.file("target.glb");
  save_glb(target, t.character, {});
  std::string log;
  const int rc = run_command(tactile_binary() + " contacts --quiet --source " + glb + " --target " +
                                 target + " --json " + out,
                             &log);
  INFO(log);
  REQUIRE(rc == 0);
  CHECK(log.find("self-contacts in 10 of 30 frames") != std::string::npos);
  const auto j = nlohmann::json::parse(read_file_text(out));
  CHECK(j["frames"] == 30);
  CHECK(j["frames_with_contacts"] == 10);
  // The foot fill window: 5 frames at 30 fps, and what that is at the clip's own rate.
  CHECK(j["settings"]["foot_window"] == 5);
  CHECK(j["settings"]["foot_window_frames"] ==
        fill_window_frames(FootContactSettings{}, j["fps"].get<float>()));
  for (int f = 0; f < 30; ++f) {
    INFO("frame " << f);
    const auto& cs = j["per_frame"][f]["contacts"];
    CHECK(cs.empty() == (f < 10 || f >= 20));
    if (cs.empty()) continue;
    // The hand joint is moved to (0.05, arm height, 0): at unit 1.75 the arms are at
    // y = 1.40 and the Spine2 cylinder spans y = 1.25..1.435 (Spine1 ends at 1.24), so the hand
    // sinks into Spine2. Contacts are sorted by (hand, other); Spine2 comes first. (The hand's
    // wrist-side skin, blended with the forearm that stays put, is stretched through the upper
    // arm: a second, genuine LeftHand-LeftArm contact.)
    CHECK(cs[0]["hand"] == "LeftHand");
    CHECK(cs[0]["other"] == "Spine2");
    CHECK(cs[0]["pairs"].size() == 3);
    CHECK(cs[0]["target_pairs"].size() == 3);
    for (const auto& p : cs[0]["target_pairs"])
      CHECK(p[0].get<int>() < t.character.mesh.vertex_count());
    // The hand reaches the chest by a joint translation, which retargeting (rotations) does
    // not copy: in the copy pose the arm is still out, so the contact is out of reach.
    CHECK(cs[0]["enforced"].is_boolean());
    CHECK(cs[0]["copy_gap_share"].get<double>() > 0);
  }
  CHECK(j["per_frame"][0]["feet"]["left_heel"] == true);
}

TEST_CASE("tactile contacts says which transferred contacts were out of reach and slid",
          "[contacts]") {
  if (!have_binary()) TACTILE_SKIP("tactile binary not built: " + tactile_binary());
  REQUIRE_SHARED_DATA();
  TempDir dir;
  const std::string out = dir.file("contacts.json");
  std::string log;
  const int rc = run_command(
      tactile_binary() + " contacts --quiet --source '" +
          data_path("characters/quaternius_rpg_monk/Monk.gltf") + "' --clip Idle --target '" +
          data_path("characters/male_base_mesh/male_base_mesh.glb") + "' --json " + out,
      &log);
  INFO(log);
  REQUIRE(rc == 0);
  CHECK(log.find("LeftHand-LeftUpLeg, RightHand-RightUpLeg are") != std::string::npos);
  CHECK(log.find("the hand keeps to the nearest point of the same part") != std::string::npos);
  CHECK(log.find("(slid to the nearest point of the part:") != std::string::npos);
  const auto j = nlohmann::json::parse(read_file_text(out));
  const auto& c = j["per_frame"][0]["contacts"][0];
  CHECK(c["slid"] == true);
  CHECK(c["enforced"] == true);
  CHECK(c["copy_gap_share"].get<double>() < 0.15);
  // The correspondence's pairs are kept beside the slid ones; the hand vertices are the same.
  REQUIRE(c["correspondence_pairs"].size() == c["target_pairs"].size());
  CHECK(c["correspondence_pairs"][0][0] == c["target_pairs"][0][0]);
  CHECK(c["correspondence_pairs"][0][1] != c["target_pairs"][0][1]);
}

TEST_CASE("tactile contacts enforces the bundled contacts on the bundled targets", "[contacts]") {
  if (!have_binary()) TACTILE_SKIP("tactile binary not built: " + tactile_binary());
  TempDir dir;
  const std::string out = dir.file("contacts.json");
  std::string log;
  const int rc = run_command(tactile_binary() + " contacts --quiet --brief --source '" +
                                 source_path("assets/characters/average.glb") + "' --motion '" +
                                 source_path("assets/motions/arms-crossed.glb") + "' --target '" +
                                 source_path("assets/characters/bulky.glb") + "' --json " + out,
                             &log);
  INFO(log);
  REQUIRE(rc == 0);
  CHECK(log.find("not enforced") == std::string::npos);
  const auto j = nlohmann::json::parse(read_file_text(out));
  int contacts = 0;
  for (const auto& f : j["per_frame"])
    for (const auto& c : f["contacts"]) {
      ++contacts;
      CHECK(c["enforced"] == true);
      CHECK(c["copy_gap_share"].get<double>() < 0.15);
    }
  CHECK(contacts > 0);
}

TEST_CASE("tactile metrics: identity result, and bad input", "[metrics]") {
  if (!have_binary()) TACTILE_SKIP("tactile binary not built: " + tactile_binary());
  TempDir dir;
  const Pressing p(dir);
  const std::string& glb = p.glb;
  const std::string out = dir.file("metrics.json");
  std::string log;
  int rc = run_command(tactile_binary() + " metrics --quiet --source " + glb + " --target " + glb +
                           " --result " + glb + " --json " + out,
                       &log);
  INFO(log);
  REQUIRE(rc == 0);
  const auto j = nlohmann::json::parse(read_file_text(out));
  CHECK(j["position_error"].get<double>() < 1e-9);
  CHECK(j["foot_accuracy"].get<double>() == 1.0);
  CHECK(j["contact_error"].get<double>() < 0.01); // the same pressed hand: pairs stay together
  CHECK(j["penetration"].get<double>() > 0.0);    // the hand is inside the chest in 10 frames
  CHECK(j["per_frame"]["penetration"].size() == 30);

  // A BVH source has no mesh: tactile contacts reports its foot contacts with a warning, and
  // refuses to transfer self-contacts it cannot see.
  const std::string bvh = dir.file("skeleton.bvh");
  save_bvh(bvh, p.c.skeleton, p.m);
  const std::string feet_json = dir.file("feet.json");
  rc = run_command(tactile_binary() + " contacts --quiet --brief --source " + bvh + " --json " +
                       feet_json + " 2>&1",
                   &log);
  CHECK(rc == 0);
  CHECK(log.find("source has no mesh: foot contacts only") != std::string::npos);
  CHECK(log.find("self-contacts not detected (no mesh)") != std::string::npos);
  {
    const auto fj = nlohmann::json::parse(read_file_text(feet_json));
    CHECK(fj["frames"] == 30);
    CHECK(fj["frames_with_contacts"] == 0);
    CHECK(fj["per_frame"][0]["feet"]["left_heel"] == true); // the pressing body stands still
  }
  rc = run_command(tactile_binary() + " contacts --source " + bvh + " --target " + glb, &log);
  CHECK(rc == 1);
  CHECK(log.find("source needs a mesh for self-contacts to transfer") != std::string::npos);
  // tactile metrics measures it all the same, but for the self-contacts it cannot see.
  const std::string bvh_json = dir.file("bvh.json");
  rc = run_command(tactile_binary() + " metrics --quiet --source " + bvh + " --target " + glb +
                       " --result " + glb + " --json " + bvh_json + " 2>&1",
                   &log);
  CHECK(rc == 0);
  CHECK(log.find("source has no mesh: no self-contacts") != std::string::npos);
  if (rc == 0) {
    const auto b = nlohmann::json::parse(read_file_text(bvh_json));
    CHECK(b["contact_error"].is_null());
    CHECK(b["foot_accuracy"].get<double>() == 1.0);
    CHECK(b["position_error"].get<double>() < 1e-9);
    CHECK(b["penetration"].get<double>() == Approx(j["penetration"].get<double>()));
  }
  const std::string missing = dir.file("no/such/dir/out.json");
  rc = run_command(tactile_binary() + " metrics --quiet --source " + glb + " --target " + glb +
                       " --result " + glb + " --json " + missing,
                   &log);
  CHECK(rc == 1);
  CHECK_FALSE(std::filesystem::exists(missing));
  rc = run_command(tactile_binary() + " metrics --source " + glb, &log);
  CHECK(rc == 2);
  // A result on another skeleton.
  rc = run_command(tactile_binary() + " metrics --quiet --source " + glb + " --target " + glb +
                       " --result " + bvh + "x",
                   &log);
  CHECK(rc == 1);
}
