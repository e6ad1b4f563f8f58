// Bad glTF input: each case must give one tactile::Error naming the file and the problem,
// never a crash. The bad files are made in a TempDir from a good synthetic (or shared) file.
#include "engine/core/error.h"
#include "engine/io/io.h"
#include "tests/io/test_gltf_reference.h"
#include "tests/support.h"

#include <filesystem>
#include <limits>

using namespace tactile;
using namespace tactile::test;

namespace {

/// load_gltf(path) must throw a tactile::Error whose message names the file and contains
/// `problem`.
void expect_error(const std::string& path, const std::string& problem) {
  INFO("file " << path << ", expected problem '" << problem << "'");
  try {
    load_gltf(path);
    FAIL("no error");
  } catch (const Error& e) {
    INFO("message: " << e.what());
    CHECK(e.file() == path);
    CHECK(std::string(e.what()).find(path) == 0);
    CHECK(std::string(e.what()).find(problem) != std::string::npos);
  }
}

/// Replaces accessor `index`'s bytes in the binary buffer with `values` (same size).
void overwrite(TestGltf& g, int index, const std::vector<float>& values) {
  const json& a = g.doc["accessors"][index];
  const json& v = g.doc["bufferViews"][a["bufferView"].get<int>()];
  std::memcpy(&g.bin[v["byteOffset"].get<size_t>()], values.data(), values.size() * 4);
}

std::string gltf_with_buffer_uri(const TempDir& dir, const std::string& uri) {
  auto g = tiny_character();
  g.finish_buffers(uri);
  std::string path = dir.file("uri.gltf");
  std::ofstream(path) << g.doc.dump();
  return path;
}

} // namespace

TEST_CASE("a missing glTF file is an error naming it", "[io]") {
  TempDir dir;
  expect_error(dir.file("nothing.glb"), "file not found");
  expect_error(dir.file("nothing.gltf"), "file not found");
}

TEST_CASE("truncated .glb files are errors, wherever they are cut", "[io]") {
  TempDir dir;
  auto g = tiny_character();
  g.write_glb(dir.file("good.glb"));
  auto bytes = read_bytes(dir.file("good.glb"));
  REQUIRE_NOTHROW(load_gltf(dir.file("good.glb")));
  for (size_t cut :
       {size_t(0), size_t(7), size_t(16), size_t(40), bytes.size() / 2, bytes.size() - 4}) {
    std::vector<unsigned char> part(bytes.begin(), bytes.begin() + long(cut));
    const std::string path = dir.file("cut" + std::to_string(cut) + ".glb");
    write_bytes(path, part);
    expect_error(path, cut == 0 ? "too short" : "truncated");
  }
  if (have_shared_data()) {
    auto cesium = read_bytes(data_path("characters/cesium_man/CesiumMan.glb"));
    cesium.resize(cesium.size() * 6 / 10);
    write_bytes(dir.file("cesium_cut.glb"), cesium);
    expect_error(dir.file("cesium_cut.glb"), "truncated");
  }
}

TEST_CASE("corrupt JSON is an error with the parser's position", "[io]") {
  TempDir dir;
  const std::string text = dir.file("broken.gltf");
  std::ofstream(text) << R"({"asset": {"version": "2.0"}, "nodes": [{"name": "a",})";
  expect_error(text, "corrupt JSON");
  // A .gltf cut in the middle.
  auto g = tiny_character();
  g.write_gltf_embedded(dir.file("whole.gltf"));
  auto bytes = read_bytes(dir.file("whole.gltf"));
  bytes.resize(bytes.size() / 2);
  write_bytes(dir.file("half.gltf"), bytes);
  expect_error(dir.file("half.gltf"), "corrupt JSON");
  // A .glb whose JSON chunk is damaged.
  g.write_glb(dir.file("json.glb"));
  auto glb = read_bytes(dir.file("json.glb"));
  glb[20] = 'x'; // the opening brace
  write_bytes(dir.file("json.glb"), glb);
  expect_error(dir.file("json.glb"), "corrupt JSON chunk");
  // Valid JSON that is not glTF.
  std::ofstream(dir.file("array.gltf")) << "[1, 2, 3]";
  expect_error(dir.file("array.gltf"), "not an object");
}

TEST_CASE("a file with no skin is refused as a character", "[io]") {
  TempDir dir;
  auto g = tiny_character(false, false);
  g.write_glb(dir.file("static.glb"));
  expect_error(dir.file("static.glb"), "has no skin");
}

TEST_CASE("NaN or Inf in key times, key values or weights is an error", "[io]") {
  TempDir dir;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  {
    auto g = tiny_character();
    int in = g.doc["animations"][0]["samplers"][0]["input"];
    overwrite(g, in, {0.0f, nan, 1.0f});
    g.write_glb(dir.file("nan_time.glb"));
    expect_error(dir.file("nan_time.glb"), "non-finite");
  }
  {
    auto g = tiny_character();
    int out = g.doc["animations"][0]["samplers"][0]["output"];
    overwrite(g, out, {0, 0, 0, 1, 0, 0, inf, 1, 0, 0, 0, 1});
    g.write_glb(dir.file("inf_value.glb"));
    expect_error(dir.file("inf_value.glb"), "non-finite");
  }
  {
    auto g = tiny_character();
    int w = g.doc["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"];
    std::vector<float> weights(20, 0.25f);
    weights[9] = nan;
    overwrite(g, w, weights);
    g.write_glb(dir.file("nan_weight.glb"));
    expect_error(dir.file("nan_weight.glb"), "non-finite");
  }
  {
    auto g = tiny_character();
    int p = g.doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"];
    overwrite(g, p, {0, 0, 0, inf, 0, 0, 0, 1, 0, 0.2f, 1, 0, 0, 2, 0});
    g.write_glb(dir.file("inf_position.glb"));
    expect_error(dir.file("inf_position.glb"), "non-finite");
  }
}

TEST_CASE("zero-frame and inconsistent animations are errors", "[io]") {
  TempDir dir;
  {
    auto g = tiny_character();
    int in = g.doc["animations"][0]["samplers"][0]["input"];
    g.doc["accessors"][in]["count"] = 0;
    g.write_glb(dir.file("zero.glb"));
    expect_error(dir.file("zero.glb"), "no keyframes");
  }
  {
    auto g = tiny_character();
    int in = g.doc["animations"][0]["samplers"][0]["input"];
    overwrite(g, in, {0.0f, 1.0f, 0.5f});
    g.write_glb(dir.file("backwards.glb"));
    expect_error(dir.file("backwards.glb"), "decrease");
  }
  {
    auto g = tiny_character();
    int out = g.doc["animations"][0]["samplers"][0]["output"];
    g.doc["accessors"][out]["count"] = 2;
    g.write_glb(dir.file("short.glb"));
    expect_error(dir.file("short.glb"), "key values for 3 key times");
  }
  {
    auto g = tiny_character();
    int out = g.doc["animations"][0]["samplers"][0]["output"];
    overwrite(g, out, {0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 1});
    g.write_glb(dir.file("zero_quat.glb"));
    expect_error(dir.file("zero_quat.glb"), "zero-length quaternion");
  }
}

TEST_CASE("animation content the reader drops is a warning", "[io]") {
  TempDir dir;
  auto has_warning = [](const Asset& a, const std::string& what) {
    for (const auto& w : a.warnings)
      if (w.find(what) != std::string::npos) return true;
    return false;
  };
  {
    auto g = tiny_character();
    int in = g.doc["animations"][0]["samplers"][0]["input"];
    overwrite(g, in, {0.0f, 0.0f, 0.0f}); // three keys, one time
    g.write_glb(dir.file("onetime.glb"));
    const Asset a = load_gltf(dir.file("onetime.glb"));
    CHECK(a.clips.at(0).frames == 1);
    CHECK(has_warning(a, "all at one time"));
  }
  {
    auto g = tiny_character();
    json ch = g.doc["animations"][0]["channels"][0];
    ch["target"]["path"] = "weights";
    g.doc["animations"][0]["channels"].push_back(ch);
    g.write_glb(dir.file("morph.glb"));
    CHECK(has_warning(load_gltf(dir.file("morph.glb")), "morph target weights"));
  }
}

TEST_CASE("a uri that leaves the file's folder is refused", "[io]") {
  TempDir dir;
  std::filesystem::create_directories(dir.path / "sub");
  // The target exists, so only the refusal can stop the read.
  auto g = tiny_character();
  g.write_gltf_external(dir.file("ok.gltf"), "data.bin");
  REQUIRE_NOTHROW(load_gltf(dir.file("ok.gltf")));
  std::filesystem::copy_file(dir.file("data.bin"), dir.file("sub/inner.bin"));
  // A file inside a subfolder is fine.
  REQUIRE_NOTHROW(load_gltf(gltf_with_buffer_uri(dir, "sub/inner.bin")));
  const std::string outside = (dir.path / "data.bin").string();
  std::filesystem::create_directories(dir.path / "model");
  for (const std::string& uri : std::vector<std::string>{
           "../data.bin", "sub/../../data.bin", "%2E%2E/data.bin", outside, "file://" + outside,
           "http://example.invalid/data.bin", "C:/data.bin"}) {
    INFO(uri);
    auto h = tiny_character();
    h.finish_buffers(uri);
    const std::string path = dir.file("model/escape.gltf");
    std::ofstream(path) << h.doc.dump();
    expect_error(path, "points outside the file's folder");
  }
  // Images are checked too, though they are never decoded.
  auto i = tiny_character();
  i.doc["images"] = json::array({{{"uri", "../../secret.png"}}});
  i.write_gltf_embedded(dir.file("image.gltf"));
  expect_error(dir.file("image.gltf"), "images[0].uri");
  // A missing external buffer is named.
  expect_error(gltf_with_buffer_uri(dir, "missing.bin"), "external file not found");
}

TEST_CASE("positions not stored as floats are refused (quantized meshes are not read)", "[io]") {
  // Read as bytes, the positions made a lattice of coincident triangles whose collision test
  // never ended.
  TempDir dir;
  auto g = tiny_character();
  int p = g.doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"];
  g.doc["accessors"][p]["componentType"] = 5121; // UNSIGNED_BYTE, 12 bytes a vertex kept
  g.write_glb(dir.file("bytes.glb"));
  expect_error(dir.file("bytes.glb"), "POSITION of mesh 0");
  expect_error(dir.file("bytes.glb"), "not stored as floats");
}

TEST_CASE("skin weights that are all zero are refused", "[io]") {
  // Every vertex went to the skin's first joint: a rigid body, no hands, and an error about
  // 'no limb vertices' seconds later in the metrics.
  TempDir dir;
  auto g = tiny_character();
  int w = g.doc["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"];
  REQUIRE(g.doc["accessors"][w]["componentType"] == 5126);
  overwrite(g, w, std::vector<float>(g.doc["accessors"][w]["count"].get<size_t>() * 4, 0.0f));
  g.write_glb(dir.file("zero.glb"));
  expect_error(dir.file("zero.glb"), "zero weights");
}

TEST_CASE("skin weights that do not sum to 1 are normalised with a warning", "[io]") {
  TempDir dir;
  auto g = tiny_character();
  int w = g.doc["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"];
  REQUIRE(g.doc["accessors"][w]["componentType"] == 5126);
  const size_t n = g.doc["accessors"][w]["count"].get<size_t>();
  std::vector<float> weights(n * 4, 0.0f);
  for (size_t v = 0; v < n; ++v)
    weights[v * 4] = v == 0 ? 1.0f : 0.8f; // one vertex as the spec asks, the others at 0.8
  overwrite(g, w, weights);
  g.write_glb(dir.file("sum.glb"));
  const Asset a = load_gltf(dir.file("sum.glb"));
  bool warned = false;
  for (const auto& m : a.warnings)
    warned |= m.find(std::to_string(n - 1) + " of " + std::to_string(n) +
                     " skinned vertices have weights that do not sum to 1 (0.8 to 0.8)") !=
              std::string::npos;
  CHECK(warned);
  for (const auto& vw : a.character.skin.weights)
    CHECK(vw[0] + vw[1] + vw[2] + vw[3] == Approx(1.0f));
}

TEST_CASE("broken references and indices are errors", "[io]") {
  TempDir dir;
  {
    auto g = tiny_character();
    int j = g.doc["meshes"][0]["primitives"][0]["attributes"]["JOINTS_0"];
    const json& a = g.doc["accessors"][j];
    g.bin[g.doc["bufferViews"][a["bufferView"].get<int>()]["byteOffset"].get<size_t>()] = 7;
    g.write_glb(dir.file("joint.glb"));
    expect_error(dir.file("joint.glb"), "refers to joint 7");
  }
  {
    auto g = tiny_character();
    int ix = g.doc["meshes"][0]["primitives"][0]["indices"];
    const json& a = g.doc["accessors"][ix];
    uint16_t bad = 40;
    std::memcpy(
        &g.bin[g.doc["bufferViews"][a["bufferView"].get<int>()]["byteOffset"].get<size_t>()], &bad,
        2);
    g.write_glb(dir.file("index.glb"));
    expect_error(dir.file("index.glb"), "refer to vertex 40");
  }
  {
    auto g = tiny_character();
    int p = g.doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"];
    g.doc["accessors"][p]["count"] = 5000;
    g.write_glb(dir.file("count.glb"));
    try {
      load_gltf(dir.file("count.glb"));
      FAIL("no error");
    } catch (const Error& e) {
      CHECK(e.file() == dir.file("count.glb"));
    }
  }
}

TEST_CASE("damaged bytes anywhere in a .glb never crash the reader", "[io]") {
  TempDir dir;
  auto g = tiny_character();
  g.write_glb(dir.file("good.glb"));
  const auto good = read_bytes(dir.file("good.glb"));
  int errors = 0, loads = 0;
  for (size_t i = 0; i < good.size(); i += 11) {
    for (unsigned char v : {0x00, 0xff, 0x7f}) {
      auto bytes = good;
      bytes[i] = v;
      const std::string path = dir.file("damaged.glb");
      write_bytes(path, bytes);
      try {
        load_gltf(path);
        ++loads;
      } catch (const Error& e) {
        ++errors;
        CHECK(e.file() == path);
      }
    }
  }
  CHECK(errors > 0);
  CHECK(loads > 0); // damage in unused bytes or harmless values still loads
}
