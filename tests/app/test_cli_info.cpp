// The CLI as a user runs it: --help of every subcommand, tactile info (text and JSON),
// tactile demo, tactile bench io; bad input exits 1 naming the file.
#include "tests/support.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

using namespace tactile::test;

namespace {

/// Subcommand names from `tactile --help` ("  NAME   summary" lines after "commands:").
std::vector<std::string> subcommands() {
  std::string out;
  REQUIRE(run_command(tactile_cmd("--help"), &out) == 0);
  std::vector<std::string> names;
  std::istringstream in(out.substr(out.find("commands:")));
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::istringstream l(line);
    std::string name;
    if (l >> name) names.push_back(name);
  }
  return names;
}

nlohmann::json info_json(const std::string& file) {
  std::string out;
  const int rc = run_command(tactile_cmd("info --json '" + file + "' 2>/dev/null"), &out);
  INFO(out);
  REQUIRE(rc == 0);
  return nlohmann::json::parse(out);
}

} // namespace

TEST_CASE("every subcommand answers --help with exit 0", "[app]") {
  const auto names = subcommands();
  REQUIRE(names.size() >= 4);
  for (const char* must : {"info", "convert", "demo", "bench"})
    CHECK(std::find(names.begin(), names.end(), must) != names.end());
  for (const auto& n : names) {
    std::string out;
    INFO(n);
    CHECK(run_command(tactile_cmd(n + " --help"), &out) == 0);
    CHECK(out.find("usage: tactile " + n) != std::string::npos);
  }
}

TEST_CASE("tactile info reports a shared character", "[app]") {
  REQUIRE_SHARED_DATA();
  std::string out;
  const std::string f = data_path("characters/gdquest_mannequiny/mannequiny-0.3.0.glb");
  REQUIRE(run_command(tactile_cmd("info '" + f + "'"), &out) == 0);
  INFO(out);
  CHECK(out.find("10366 vertices, 13932 triangles") != std::string::npos);
  CHECK(out.find("humanoid   usable") != std::string::npos);
  CHECK(out.find("upperarm.l  [LeftArm]") != std::string::npos);
  CHECK(out.find("T-pose") != std::string::npos);
  CHECK(out.find("clips      10") != std::string::npos);
  CHECK(out.find("Spine1: none") != std::string::npos);
}

TEST_CASE("tactile info --json is one JSON object with the same facts", "[app]") {
  REQUIRE_SHARED_DATA();
  const auto j = info_json(data_path("characters/kaykit_adventurers/Rig_Medium_General.glb"));
  CHECK(j["format"] == "glTF");
  CHECK(j["humanoid"]["usable"] == true);
  CHECK(j["humanoid"]["map"]["LeftHand"] == "hand.l");
  CHECK(j["humanoid"]["map"]["Neck"].is_null());
  CHECK(j["bind_pose"]["kind"] == "T-pose");
  CHECK(j["facing"]["description"] == "+Z");
  CHECK(info_json(data_path(
            "characters/male_base_mesh/male_base_mesh.glb"))["facing"]["description"] == "+X");
  CHECK(j["mesh"]["vertices"] == 6675);
  CHECK(j["mesh"]["parts"].size() == 6);
  CHECK(j["clips"].size() == 15);
  CHECK(j["height_m"].get<double>() > 2.0);
  int canonical = 0;
  for (const auto& t : j["skeleton"]["tree"])
    canonical += !t["canonical"].is_null();
  CHECK(canonical == 18);

  const auto b = info_json(data_path("motions/cmu/cmu_131_01_start_walk_stop.bvh"));
  CHECK(b["format"] == "BVH");
  CHECK(b["mesh"].is_null());
  CHECK(b["clips"][0]["frames"] == 994);
  CHECK(b["humanoid"]["map"]["LeftArm"] == "LeftShoulder");
  CHECK(b["bind_pose"]["description"] == "arms down");
}

TEST_CASE("tactile info succeeds on every shared file", "[app]") {
  REQUIRE_SHARED_DATA();
  for (const char* f :
       {"characters/cesium_man/CesiumMan.glb", "characters/kaykit_adventurers/Barbarian.glb",
        "characters/quaternius_rpg_monk/Monk.gltf", "characters/male_base_mesh/male_base_mesh.glb",
        "motions/cmu/cmu_02_10_wash_self.bvh", "motions/cmu/cmu_02_01_walk.bvh",
        "motions/cmu/cmu_13_14_laugh.bvh", "motions/cmu/cmu_16_36_run.bvh"}) {
    INFO(f);
    const auto j = info_json(data_path(f));
    CHECK(j["humanoid"]["usable"] == true);
  }
}

TEST_CASE("tactile info on bad input exits 1 naming the file", "[app]") {
  TempDir dir;
  std::string out;
  const std::string missing = dir.file("no_such_character.glb");
  CHECK(run_command(tactile_cmd("info '" + missing + "'"), &out) == 1);
  CHECK(out.find("no_such_character.glb") != std::string::npos);
  CHECK(out.find("tactile info: error:") != std::string::npos);

  const std::string corrupt = dir.file("corrupt.glb");
  std::ofstream(corrupt) << "glTF this is not a binary glTF";
  CHECK(run_command(tactile_cmd("info '" + corrupt + "'"), &out) == 1);
  CHECK(out.find("corrupt.glb") != std::string::npos);

  const std::string text = dir.file("notes.txt");
  std::ofstream(text) << "hello";
  CHECK(run_command(tactile_cmd("info '" + text + "'"), &out) == 1);
  CHECK(out.find("notes.txt") != std::string::npos);

  CHECK(run_command(tactile_cmd("info"), &out) == 2); // missing argument: usage error
  CHECK(run_command(tactile_cmd("info --bogus x"), &out) == 2);

  // Standard output that cannot be written (a full disk) is an error, not a silent exit 0.
  if (std::filesystem::is_character_file("/dev/full")) {
    const std::string to_full =
        "{ " + tactile_cmd("info --json '" + source_path("assets/characters/slim.glb") + "'") +
        " 2>&3 >/dev/full; } 3>&1";
    CHECK(run_command(to_full, &out) == 1);
    CHECK(out.find("writing to standard output failed") != std::string::npos);
  }
}

TEST_CASE("tactile info --map applies a JSON override and reports its errors", "[app]") {
  REQUIRE_SHARED_DATA();
  TempDir dir;
  const std::string f = data_path("characters/kaykit_adventurers/Barbarian.glb");
  const std::string good = dir.file("map.json"), bad = dir.file("bad.json");
  std::ofstream(good) << R"({"LeftHand": "wrist.l"})";
  std::ofstream(bad) << R"({"LeftHand": "no_such_joint"})";
  std::string out;
  REQUIRE(run_command(tactile_cmd("info --json --map '" + good + "' '" + f + "'"), &out) == 0);
  CHECK(nlohmann::json::parse(out)["humanoid"]["map"]["LeftHand"] == "wrist.l");
  CHECK(run_command(tactile_cmd("info --map '" + bad + "' '" + f + "'"), &out) == 1);
  CHECK(out.find("bad.json") != std::string::npos);
  CHECK(out.find("no_such_joint") != std::string::npos);
}

TEST_CASE("tactile demo without a display renders the bundled retarget to a video", "[app]") {
  TempDir dir;
  const std::string out = dir.file("demo.mp4");
  std::string log;
  const int rc =
      run_command("env -u DISPLAY -u WAYLAND_DISPLAY " +
                      tactile_cmd("demo --frames 4 --method copy-ik --out '" + out + "'"),
                  &log);
  INFO(log);
  REQUIRE(rc == 0);
  CHECK(log.find("copy beside copy-ik") != std::string::npos);
  CHECK(log.find("demo video: ") != std::string::npos);
  CHECK(std::filesystem::file_size(out) > 1000);
  CHECK(run_command(tactile_cmd("demo --motion no-such-motion --offscreen"), &log) == 1);
  CHECK(log.find("no-such-motion.glb") != std::string::npos);
}

TEST_CASE("tactile bench io --json prints named figures", "[app]") {
  REQUIRE_SHARED_DATA();
  std::string out;
  const int rc = run_command(tactile_cmd("bench io --quick --runs 1 --json 2>/dev/null"), &out);
  INFO(out);
  REQUIRE(rc == 0);
  const auto j = nlohmann::json::parse(out);
  CHECK(j["area"] == "io");
  CHECK(j["figures"].size() >= 3);
  CHECK(j["figures"]["fk_lbs_fps"].get<double>() > 0);
  CHECK(j["units"]["fk_lbs_fps"] == "fps");
  CHECK(run_command(tactile_cmd("bench no_such_area"), &out) == 2);
  CHECK(out.find("io") != std::string::npos);
}

TEST_CASE("tactile bench view without a display fails and says how to run it", "[app]") {
  std::string out;
  const int rc =
      run_command("env -u DISPLAY " + tactile_cmd("bench view --quick --runs 1 --json 2>&1"), &out);
  INFO(out);
  CHECK(rc == 1); // a script must not read an empty figure list as a measurement
  CHECK(out.find("no display") != std::string::npos);
  CHECK(out.find("xvfb-run") != std::string::npos);
  CHECK(out.find("\"figures\"") == std::string::npos);
}
