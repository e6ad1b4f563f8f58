// `tactile render` end to end (skipped when the tactile binary has not been built): refusals
// with clear messages and no output, a small PNG render of shared-data characters, and one of
// the bundled walk with the following camera.
#include "tests/support.h"

#include <filesystem>

namespace fs = std::filesystem;
using tactile::test::run_command;
using tactile::test::tactile_binary;

namespace {
bool have_binary() {
  return fs::exists(tactile_binary());
}
std::string quoted(const std::string& s) {
  return "'" + s + "'";
}
} // namespace

TEST_CASE("tactile render refuses bad sizes, methods and outputs", "[render]") {
  if (!have_binary()) TACTILE_SKIP("tactile binary not built: " + tactile_binary());
  tactile::test::TempDir d;
  std::string out;
  int rc = run_command("env -u DISPLAY " + tactile_binary() + " render --width 321 --out " +
                           quoted(d.file("odd.mp4")),
                       &out);
  INFO(out);
  CHECK(rc == 1);
  CHECK(out.find("even") != std::string::npos);
  rc = run_command(
      tactile_binary() + " render --methods copy,telepathy --out " + quoted(d.file("x.mp4")), &out);
  CHECK(rc == 2);
  CHECK(out.find("telepathy") != std::string::npos);
  rc =
      run_command(tactile_binary() + " render --camera top --out " + quoted(d.file("x.mp4")), &out);
  CHECK(rc == 2);
  rc = run_command(tactile_binary() + " render --out " + quoted(d.file("no/such/dir/x.mp4")), &out);
  CHECK(rc == 1);
  CHECK(out.find("does not exist") != std::string::npos);
  CHECK(fs::is_empty(d.path));
}

TEST_CASE("tactile render writes PNG frames of a shared-data retarget without a display",
          "[render]") {
  REQUIRE_SHARED_DATA();
  if (!have_binary()) TACTILE_SKIP("tactile binary not built: " + tactile_binary());
  tactile::test::TempDir d;
  const std::string src =
      tactile::test::data_path("characters/kaykit_adventurers/Rig_Medium_General.glb");
  const std::string tgt = tactile::test::data_path("characters/kaykit_adventurers/Barbarian.glb");
  std::string out;
  int rc = run_command("env -u DISPLAY " + tactile_binary() + " render --quiet --source " +
                           quoted(src) + " --clip Interact --target " + quoted(tgt) +
                           " --frames 3 --width 320 --height 180 --samples 0 --out " +
                           quoted(d.file("frames") + "/"),
                       &out);
  INFO(out);
  REQUIRE(rc == 0);
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(d.file("frames")))
    names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  CHECK(names == std::vector<std::string>{"frame_00000.png", "frame_00001.png", "frame_00002.png"});
  CHECK(out.find("3 frames, 320x180") != std::string::npos);
}

TEST_CASE("tactile render --follow renders the bundled walk", "[render]") {
  if (!have_binary()) TACTILE_SKIP("tactile binary not built: " + tactile_binary());
  tactile::test::TempDir d;
  std::string out;
  int rc =
      run_command("env -u DISPLAY " + tactile_binary() + " render --quiet --source " +
                      quoted(tactile::test::source_path("assets/motions/walk.glb")) + " --target " +
                      quoted(tactile::test::source_path("assets/characters/child.glb")) +
                      " --follow --camera side --frames 2 --width 320 --height 180 "
                      "--samples 0 --out " +
                      quoted(d.file("frames") + "/"),
                  &out);
  INFO(out);
  REQUIRE(rc == 0);
  CHECK(fs::exists(d.file("frames") + "/frame_00001.png"));
  CHECK(out.find("2 frames, 320x180") != std::string::npos);
}
