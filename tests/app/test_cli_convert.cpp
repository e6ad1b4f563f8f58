// tactile convert: round trips through our model, and no output file on any failure.
#include "tests/support.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

using namespace tactile::test;
namespace fs = std::filesystem;

namespace {

nlohmann::json info_json(const std::string& file) {
  std::string out;
  const int rc = run_command(tactile_cmd("info --json '" + file + "' 2>/dev/null"), &out);
  INFO(out);
  REQUIRE(rc == 0);
  return nlohmann::json::parse(out);
}

} // namespace

TEST_CASE("convert glTF to glb keeps mesh, skin, clips and the humanoid map", "[app]") {
  REQUIRE_SHARED_DATA();
  TempDir dir;
  const std::string in = data_path("characters/cesium_man/CesiumMan.glb");
  const std::string out = dir.file("cesium.glb");
  std::string log;
  REQUIRE(run_command(tactile_cmd("convert '" + in + "' --out '" + out + "'"), &log) == 0);
  INFO(log);
  REQUIRE(fs::exists(out));
  const auto a = info_json(in), b = info_json(out);
  CHECK(b["mesh"]["vertices"] == a["mesh"]["vertices"]);
  CHECK(b["mesh"]["triangles"] == a["mesh"]["triangles"]);
  CHECK(b["mesh"]["max_influences"] == a["mesh"]["max_influences"]);
  CHECK(b["clips"].size() == a["clips"].size());
  CHECK(b["clips"][0]["frames"] == a["clips"][0]["frames"]);
  CHECK(b["humanoid"]["map"] == a["humanoid"]["map"]);
  CHECK(b["height_m"].get<double>() == Approx(a["height_m"].get<double>()).epsilon(1e-3));
}

TEST_CASE("convert with --clip keeps only that clip", "[app]") {
  REQUIRE_SHARED_DATA();
  TempDir dir;
  const std::string in = data_path("characters/kaykit_adventurers/Rig_Medium_MovementBasic.glb");
  const std::string out = dir.file("walk.glb");
  std::string log;
  REQUIRE(run_command(tactile_cmd("convert '" + in + "' --clip Walking_A --out '" + out + "'"),
                      &log) == 0);
  const auto b = info_json(out);
  REQUIRE(b["clips"].size() == 1);
  CHECK(b["clips"][0]["name"] == "Walking_A");
  CHECK(run_command(
            tactile_cmd("convert '" + in + "' --clip Dancing --out '" + dir.file("x.glb") + "'"),
            &log) == 1);
  CHECK(log.find("Walking_A") != std::string::npos); // the error lists the clips
  CHECK_FALSE(fs::exists(dir.file("x.glb")));
}

TEST_CASE("convert BVH to BVH and glTF to BVH keep the motion", "[app]") {
  REQUIRE_SHARED_DATA();
  TempDir dir;
  std::string log;
  const std::string bvh = data_path("motions/cmu/cmu_131_01_start_walk_stop.bvh");
  const std::string out = dir.file("walk.bvh");
  REQUIRE(run_command(tactile_cmd("convert '" + bvh + "' --out '" + out + "'"), &log) == 0);
  const auto a = info_json(bvh), b = info_json(out);
  CHECK(b["clips"][0]["frames"] == a["clips"][0]["frames"]);
  CHECK(b["clips"][0]["fps"] == a["clips"][0]["fps"]);
  CHECK(b["humanoid"]["map"] == a["humanoid"]["map"]);

  const std::string gl = data_path("characters/gdquest_mannequiny/mannequiny-0.3.0.glb");
  const std::string out2 = dir.file("mannequin.bvh");
  REQUIRE(run_command(tactile_cmd("convert '" + gl + "' --clip 0 --out '" + out2 + "'"), &log) ==
          0);
  const auto g = info_json(gl), h = info_json(out2);
  CHECK(h["clips"][0]["frames"] == g["clips"][0]["frames"]);
  CHECK(h["mesh"].is_null());
  CHECK(h["humanoid"]["usable"] == true);
}

TEST_CASE("convert failures leave no output file", "[app]") {
  REQUIRE_SHARED_DATA();
  TempDir dir;
  std::string log;
  const std::string in = data_path("characters/cesium_man/CesiumMan.glb");
  SECTION("unwritable folder") {
    const std::string out = dir.file("no_such_folder/out.glb");
    CHECK(run_command(tactile_cmd("convert '" + in + "' --out '" + out + "'"), &log) != 0);
    CHECK(log.find("out.glb") != std::string::npos);
    CHECK_FALSE(fs::exists(out));
  }
  SECTION("a file where the folder should be") {
    const std::string blocker = dir.file("plain_file");
    std::ofstream(blocker) << "x";
    const std::string out = blocker + "/out.glb";
    CHECK(run_command(tactile_cmd("convert '" + in + "' --out '" + out + "'"), &log) != 0);
    CHECK_FALSE(fs::exists(out));
  }
  SECTION("BVH to glb: no mesh") {
    const std::string out = dir.file("motion.glb");
    CHECK(run_command(tactile_cmd("convert '" + data_path("motions/cmu/cmu_16_36_run.bvh") +
                                  "' --out '" + out + "'"),
                      &log) == 1);
    CHECK(log.find("no mesh") != std::string::npos);
    CHECK_FALSE(fs::exists(out));
  }
  SECTION("a glTF without clips to BVH") {
    const std::string out = dir.file("still.bvh");
    CHECK(run_command(tactile_cmd("convert '" +
                                  data_path("characters/kaykit_adventurers/Barbarian.glb") +
                                  "' --out '" + out + "'"),
                      &log) == 1);
    CHECK(log.find("no animation clips") != std::string::npos);
    CHECK_FALSE(fs::exists(out));
  }
  SECTION("unknown output type, missing --out") {
    CHECK(run_command(tactile_cmd("convert '" + in + "' --out '" + dir.file("x.fbx") + "'"),
                      &log) == 1);
    CHECK(log.find("x.fbx") != std::string::npos);
    CHECK(run_command(tactile_cmd("convert '" + in + "'"), &log) == 2);
  }
  // Nothing but what the sections made themselves stays in the folder.
  for (const auto& e : fs::directory_iterator(dir.path))
    CHECK((e.path().filename() == "plain_file"));
}
