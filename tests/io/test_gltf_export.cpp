// save_glb: export -> load_gltf round trips (mesh, skin, parts, every clip frame), the Khronos
// validator on exported files (skipped when the npm package is not installed), and failure
// cases (unwritable path, invalid character) that must leave no file behind.
#include "engine/core/error.h"
#include "engine/core/kinematics.h"
#include "engine/io/io.h"
#include "tests/io/test_gltf_reference.h"
#include "tests/support.h"

#include <filesystem>

using namespace tactile;
using namespace tactile::test;

namespace {

/// A synthetic character: a 3-joint chain with three leaf joints and a scaled, rotated root
/// (FBX style), two parts, vertices with six influences, and (below) a clip that rotates,
/// translates and scales.
Character synthetic_character() {
  Character c;
  c.name = "synthetic";
  Skeleton& s = c.skeleton;
  s.names = {"root", "mid", "tip", "leaf1", "leaf2", "leaf3"};
  s.parents = {-1, 0, 1, 1, 2, 2};
  s.rest.resize(6);
  s.rest[0].scale = Vec3::Constant(0.01f); // centimetre file units under a metre root
  s.rest[0].rotation = Quat(Eigen::AngleAxisf(float(M_PI / 2), Vec3::UnitX()));
  s.rest[1].translation = Vec3(0, 0, 100);
  s.rest[2].translation = Vec3(0, 0, 80);
  s.rest[3].translation = Vec3(10, 0, 20);
  s.rest[4].translation = Vec3(-10, 0, 30);
  s.rest[5].translation = Vec3(0, 10, 40);
  Mesh& m = c.mesh;
  for (int i = 0; i < 12; ++i)
    m.positions.push_back(Vec3(0.1f * float(i % 2), 0.2f * float(i / 2), 0));
  for (int base : {0, 6}) // a strip per part, no triangle spans both parts
    for (int i = base; i <= base + 2; i += 2) {
      m.triangles.push_back({uint32_t(i), uint32_t(i + 1), uint32_t(i + 2)});
      m.triangles.push_back({uint32_t(i + 1), uint32_t(i + 3), uint32_t(i + 2)});
    }
  for (int i = 0; i < 12; ++i)
    m.part.push_back(i < 6 ? 0 : 1);
  m.part_names = {"lower", "upper"};
  m.compute_normals();
  c.skin.joints.resize(12);
  c.skin.weights.resize(12);
  for (int v = 0; v < 12; ++v) {
    c.skin.joints[v] = {0, 1, 2, 3, 4, 5, 0, 0};
    c.skin.weights[v] = {0.1f, 0.2f, 0.3f, 0.15f, 0.15f + 0.01f * float(v), 0.1f, 0, 0};
  }
  c.skin.normalize();
  for (const auto& w : s.rest_world())
    c.skin.inverse_bind.push_back(w.inverse());
  return c;
}

Motion synthetic_clip(const Skeleton& s) {
  Motion m = Motion::rest_pose(s, 20, 30);
  m.name = "wave";
  for (int f = 0; f < m.frames; ++f) {
    float a = 0.1f * float(f);
    m.rotation(f, 1) = Quat(Eigen::AngleAxisf(a, Vec3(1, 1, 0).normalized()));
    m.rotation(f, 2) = Quat(Eigen::AngleAxisf(-a, Vec3::UnitY()));
    m.translation(f, 0) = Vec3(0.01f * float(f), 0, 0);
    m.scales[size_t(f) * m.joints + 2] = Vec3::Constant(1.0f + 0.02f * float(f));
    // A constant tilt of 0.02 degrees off the rest rotation must survive too.
    m.rotation(f, 0) = s.rest[0].rotation * Quat(Eigen::AngleAxisf(3e-4f, Vec3::UnitY()));
  }
  return m;
}

/// Joint world positions of every frame of every clip agree within tol.
void check_same_motion(const Asset& a, const Asset& b, float tol) {
  REQUIRE(a.clips.size() == b.clips.size());
  const Skeleton& sa = a.character.skeleton;
  const Skeleton& sb = b.character.skeleton;
  REQUIRE(sa.names == sb.names);
  REQUIRE(sa.parents == sb.parents);
  for (size_t c = 0; c < a.clips.size(); ++c) {
    INFO("clip " << a.clips[c].name);
    CHECK(b.clips[c].name == a.clips[c].name);
    CHECK(b.clips[c].fps == a.clips[c].fps);
    REQUIRE(b.clips[c].frames == a.clips[c].frames);
    auto pa = joint_positions_all(sa, a.clips[c]);
    auto pb = joint_positions_all(sb, b.clips[c]);
    float worst = 0;
    for (size_t i = 0; i < pa.size(); ++i)
      worst = std::max(worst, (pa[i] - pb[i]).norm());
    CHECK(worst <= tol);
  }
}

void check_same_character(const Character& a, const Character& b, float tol) {
  REQUIRE(a.mesh.vertex_count() == b.mesh.vertex_count());
  CHECK(a.mesh.triangles == b.mesh.triangles);
  CHECK(a.mesh.part == b.mesh.part);
  CHECK(a.mesh.part_names == b.mesh.part_names);
  float worst = 0, worst_w = 0;
  const int nj = a.skeleton.size();
  for (int v = 0; v < a.mesh.vertex_count(); ++v) {
    worst = std::max(worst, (a.mesh.positions[v] - b.mesh.positions[v]).norm());
    // Per-joint weight sums (duplicate joints in a slot list are merged on export).
    std::vector<float> wa(nj, 0), wb(nj, 0);
    for (int k = 0; k < Skin::kMaxInfluences; ++k) {
      wa[a.skin.joints[v][k]] += a.skin.weights[v][k];
      wb[b.skin.joints[v][k]] += b.skin.weights[v][k];
    }
    for (int j = 0; j < nj; ++j)
      worst_w = std::max(worst_w, std::abs(wa[j] - wb[j]));
  }
  CHECK(worst <= tol);
  CHECK(worst_w <= 1e-6f);
  auto wa = a.skeleton.rest_world(), wb = b.skeleton.rest_world();
  for (size_t j = 0; j < wa.size(); ++j)
    CHECK((wa[j].block<3, 1>(0, 3) - wb[j].block<3, 1>(0, 3)).norm() <= tol);
}

/// "node .../gltf_validate.js MODULE " when node and the npm package are installed, else "".
std::string validator_command() {
  const std::string module = std::string(TACTILE_BINARY_DIR) + "/tools/node_modules/gltf-validator";
  if (!std::filesystem::exists(module + "/index.js")) return "";
  if (run_command("node --version") != 0) return "";
  return "node '" + source_path("tests/io/gltf_validate.js") + "' '" + module + "' ";
}

} // namespace

TEST_CASE("export -> import round trip of a synthetic character keeps everything", "[io]") {
  TempDir dir;
  Character c = synthetic_character();
  Asset in;
  in.character = c;
  in.clips = {synthetic_clip(c.skeleton)};
  const std::string path = dir.file("synthetic.glb");
  save_glb(path, c, in.clips);
  Asset out = load_gltf(path);
  CHECK(out.character.name == "synthetic");
  check_same_character(c, out.character, 1e-6f);
  check_same_motion(in, out, 1e-5f);
  // Six influences survive (JOINTS_1/WEIGHTS_1 are written).
  CHECK(out.character.skin.weights[0][5] > 0);
  CHECK(!out.clips[0].scales.empty());
  // The exported file is a plain glTF a by-hand reader understands: joints in order, skin.
  RefGltf ref(path);
  CHECK(ref.doc["skins"][0]["joints"].size() == 6);
  CHECK(ref.doc["meshes"][0]["primitives"].size() == 2);
  CHECK(ref.doc["meshes"][0]["primitives"][0]["attributes"].contains("JOINTS_1"));
  CHECK(ref.doc["animations"][0]["samplers"][0]["interpolation"] == "LINEAR");
}

TEST_CASE("clips written at any common rate read back at it, frame for frame", "[io]") {
  // A clip at 15 fps lies on the 30 fps grid too: it read back as 30 fps with twice the frames
  // (`retarget --fps 15` then `info`: 139 frames @ 30 instead of 70 @ 15).
  TempDir dir;
  Character c = synthetic_character();
  for (float fps : {10.0f, 12.0f, 15.0f, 20.0f, 24.0f, 30.0f, 48.0f, 60.0f}) {
    INFO("fps " << fps);
    Asset in;
    in.character = c;
    Motion m = synthetic_clip(c.skeleton);
    m.fps = fps;
    in.clips = {m};
    const std::string path = dir.file("rate.glb");
    save_glb(path, c, in.clips);
    check_same_motion(in, load_gltf(path), 1e-5f);
  }
}

TEST_CASE("a motion without scale tracks keeps a scaled rest on export", "[io]") {
  // Motion::scales empty means scale 1 everywhere; the root's rest scale 0.01 must not leak.
  TempDir dir;
  Character c = synthetic_character();
  Motion m = synthetic_clip(c.skeleton);
  m.scales.clear();
  Asset in;
  in.character = c;
  in.clips = {m};
  save_glb(dir.file("s.glb"), c, in.clips);
  Asset out = load_gltf(dir.file("s.glb"));
  // Without the 0.01 root scale the joints are ~200 m out: float precision there is ~2e-5 m.
  check_same_motion(in, out, 1e-4f);
}

TEST_CASE("shared characters survive export and re-import", "[io]") {
  REQUIRE_SHARED_DATA();
  TempDir dir;
  for (const std::string& rel :
       std::vector<std::string>{"characters/cesium_man/CesiumMan.glb",
                                "characters/gdquest_mannequiny/mannequiny-0.3.0.glb",
                                "characters/quaternius_rpg_monk/Monk.gltf",
                                "characters/kaykit_adventurers/Barbarian.glb"}) {
    INFO(rel);
    Asset a = load_gltf(data_path(rel));
    const std::string out = dir.file("out.glb");
    save_glb(out, a.character, a.clips);
    Asset b = load_gltf(out);
    const float h = a.character.height();
    check_same_character(a.character, b.character, 1e-5f * h);
    check_same_motion(a, b, 1e-4f * h);
  }
}

TEST_CASE("a skeleton-only character exports and re-imports", "[io]") {
  TempDir dir;
  Character c = synthetic_character();
  c.mesh = Mesh();
  c.skin = Skin();
  Motion m = synthetic_clip(c.skeleton);
  save_glb(dir.file("bones.glb"), c, {m});
  Asset b = load_gltf(dir.file("bones.glb"));
  CHECK(!b.character.has_mesh());
  REQUIRE(b.clips.size() == 1);
  Asset in;
  in.character = c;
  in.clips = {m};
  check_same_motion(in, b, 1e-5f);
}

TEST_CASE("exported files pass the Khronos glTF validator with 0 errors", "[io]") {
  const std::string cmd = validator_command();
  if (cmd.empty())
    TACTILE_SKIP("gltf-validator not installed in " + std::string(TACTILE_BINARY_DIR) +
                 "/tools (./tactile.sh test installs it with npm) or node missing");
  TempDir dir;
  std::vector<std::string> files;
  Character c = synthetic_character();
  save_glb(dir.file("synthetic.glb"), c, {synthetic_clip(c.skeleton)});
  files.push_back(dir.file("synthetic.glb"));
  if (have_shared_data()) {
    for (const std::string& rel :
         std::vector<std::string>{"characters/gdquest_mannequiny/mannequiny-0.3.0.glb",
                                  "characters/quaternius_rpg_monk/Monk.gltf",
                                  "characters/kaykit_adventurers/Rig_Medium_General.glb"}) {
      Asset a = load_gltf(data_path(rel));
      std::string out = dir.file(std::filesystem::path(rel).stem().string() + ".glb");
      save_glb(out, a.character, a.clips);
      files.push_back(out);
    }
  }
  for (const auto& f : files) {
    std::string output;
    int rc = run_command(cmd + "'" + f + "'", &output);
    INFO(output);
    CHECK(rc == 0);
    CHECK(output.find(": 0 errors") != std::string::npos);
  }
}

TEST_CASE("save_glb failures name the file and leave nothing behind", "[io]") {
  TempDir dir;
  Character c = synthetic_character();
  const std::string missing_dir = dir.file("no/such/folder/x.glb");
  CHECK_THROWS_WITH(save_glb(missing_dir, c, {}), Catch::Contains(missing_dir));
  CHECK(!std::filesystem::exists(missing_dir));

  Motion bad = synthetic_clip(c.skeleton);
  bad.rotations[5] = Quat(NAN, 0, 0, 1);
  const std::string path = dir.file("bad.glb");
  CHECK_THROWS_WITH(save_glb(path, c, {bad}),
                    Catch::Contains(path) && Catch::Contains("non-finite"));
  CHECK(!std::filesystem::exists(path));

  Character broken = c;
  broken.skin.weights.pop_back();
  CHECK_THROWS_WITH(save_glb(path, broken, {}), Catch::Contains(path) && Catch::Contains("skin"));
  CHECK(!std::filesystem::exists(path));
  // Nothing but the folder we made remains.
  int entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path))
    ++entries;
  CHECK(entries == 0);
}
