// The bundled assets (assets/) are exactly what the generator writes: regenerate every unit
// into a temporary folder and compare byte for byte; no stray files; the bundle stays small;
// the annotations of the bundled motions hold on the bundled average character.
#include "engine/core/files.h"
#include "engine/generator/bundle.h"
#include "engine/generator/motions.h"
#include "engine/io/io.h"
#include "tests/support.h"

#include <filesystem>
#include <set>

using namespace tactile;
using namespace tactile::gen;
namespace fs = std::filesystem;

TEST_CASE("assets/ regenerates bit for bit from the generator", "[generator][bundle]") {
  const fs::path assets = test::source_path("assets");
  REQUIRE(fs::is_directory(assets / "characters"));
  test::TempDir tmp;
  write_bundle(tmp.path.string()); // every unit, as `tactile make-assets` does
  std::uintmax_t total = 0;
  for (const auto& f : bundle_files()) {
    INFO(f);
    REQUIRE(fs::exists(assets / f));
    const auto want = read_file_bytes((tmp.path / f).string());
    const auto have = read_file_bytes((assets / f).string());
    CHECK(want.size() == have.size());
    CHECK(want == have);
    total += have.size();
  }
  // The budget is 10 MB for assets/ (network weights share it).
  CHECK(total < 10'000'000);
  // Nothing in characters/ or motions/ that the generator does not write.
  const auto files = bundle_files();
  const std::set<std::string> known(files.begin(), files.end());
  for (const char* dir : {"characters", "motions"})
    for (const auto& e : fs::directory_iterator(assets / dir)) {
      const std::string rel = std::string(dir) + "/" + e.path().filename().string();
      INFO(rel);
      CHECK(known.count(rel) == 1);
    }
}

TEST_CASE("bundle units are listed and unknown units refused", "[generator][bundle]") {
  const auto units = bundle_units();
  CHECK(units.size() == bundle_presets().size() + motion_names().size() +
                            (bundle_presets().size() - 1) * bundle_reference_motions().size() + 1);
  CHECK(bundle_unit_files("references/bulky/clap") ==
        std::vector<std::string>{"references/bulky/clap.bvh"});
  CHECK(bundle_unit_files("motions/clap") ==
        std::vector<std::string>{"motions/clap.glb", "motions/clap.bvh",
                                 "motions/clap.contacts.json"});
  CHECK(bundle_unit_files("characters/bulky") == std::vector<std::string>{"characters/bulky.glb"});
  try {
    write_bundle("/nonexistent-tactile-dir/x", {"motions/dance"});
    FAIL("unknown unit accepted");
  } catch (const Error& e) {
    CHECK(std::string(e.what()).find("unknown asset unit 'motions/dance'") != std::string::npos);
    CHECK(std::string(e.what()).find("motions/clap") != std::string::npos);
  }
  CHECK(!fs::exists("/nonexistent-tactile-dir"));
}

TEST_CASE("bundled motion annotations hold on the bundled average character",
          "[generator][bundle]") {
  const fs::path assets = test::source_path("assets");
  for (const auto& m : motion_names()) {
    INFO(m);
    const Asset a = load_asset((assets / "motions" / (m + ".glb")).string());
    REQUIRE(a.clips.size() == 1);
    const auto json = nlohmann::json::parse(
        read_file_text((assets / "motions" / (m + ".contacts.json")).string()));
    const MotionAnnotation ann = MotionAnnotation::from_json(json, m);
    REQUIRE(int(ann.frames.size()) == a.clips[0].frames);
    const AnnotationCheck ch = check_annotation(a.character, a.clips[0], ann);
    INFO(ch.problem);
    CHECK(ch.problem.empty());
    CHECK(ch.max_pair_distance <= 0.005f);
    CHECK(ch.max_hand_depth <= 0.005f);
    if (m != "walk" && m != "jump") CHECK(ch.contact_frames > 0);
  }
}
