// load_gltf on the shared characters (made by other tools) and on small synthetic files:
// skeleton with ancestors, reference pose from the inverse bind matrices, rigid meshes, LBS
// at the bind pose, and posed joints/vertices checked against a by-hand reading of the file.
#include "engine/core/error.h"
#include "engine/core/kinematics.h"
#include "engine/io/gltf_internal.h"
#include "engine/io/io.h"
#include "tests/io/test_gltf_reference.h"
#include "tests/support.h"

#include <filesystem>
#include <map>

using namespace tactile;
using namespace tactile::test;

namespace {

std::vector<std::string> shared_gltf_files() {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(shared_data())) {
    std::string ext = e.path().extension().string();
    if (ext == ".glb" || ext == ".gltf") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

const std::string kCesium = "characters/cesium_man/CesiumMan.glb";
const std::string kMannequiny = "characters/gdquest_mannequiny/mannequiny-0.3.0.glb";
const std::string kMonk = "characters/quaternius_rpg_monk/Monk.gltf";
const std::string kBarbarian = "characters/kaykit_adventurers/Barbarian.glb";
const std::string kKayKitMoves = "characters/kaykit_adventurers/Rig_Medium_MovementBasic.glb";

/// First key time of animation `a` (frame 0 of the Motion is there).
double clip_start(const RefGltf& ref, int a) {
  double t0 = 1e30;
  for (const auto& s : ref.doc["animations"][a]["samplers"])
    t0 = std::min(t0, ref.accessor(s["input"])[0]);
  return t0;
}

/// Vertex positions glTF draws for the given node world matrices, in load_gltf's order (mesh
/// nodes by index, primitives in order): skinned sum_k w_k G_k IBM_k v, rigid G_node v.
std::vector<Eigen::Vector3d> skin_by_hand(const RefGltf& ref, const std::vector<Mat4d>& world) {
  std::vector<Eigen::Vector3d> out;
  for (int n = 0; n < ref.node_count(); ++n) {
    const json& node = ref.doc["nodes"][n];
    if (!node.contains("mesh")) continue;
    const json& mesh = ref.doc["meshes"][node["mesh"].get<int>()];
    std::vector<Mat4d> skin_mats;
    if (node.contains("skin")) {
      const json& skin = ref.doc["skins"][node["skin"].get<int>()];
      auto ibm = ref.accessor(skin["inverseBindMatrices"]);
      for (size_t k = 0; k < skin["joints"].size(); ++k) {
        Mat4d m;
        for (int e = 0; e < 16; ++e)
          m(e % 4, e / 4) = ibm[k * 16 + e];
        skin_mats.push_back(world[skin["joints"][k].get<int>()] * m);
      }
    }
    for (const json& prim : mesh["primitives"]) {
      auto pos = ref.accessor(prim["attributes"]["POSITION"]);
      std::vector<double> j, w;
      if (!skin_mats.empty()) {
        j = ref.accessor(prim["attributes"]["JOINTS_0"]);
        w = ref.accessor(prim["attributes"]["WEIGHTS_0"]);
      }
      for (size_t v = 0; v < pos.size() / 3; ++v) {
        Eigen::Vector4d p(pos[v * 3], pos[v * 3 + 1], pos[v * 3 + 2], 1);
        Mat4d m = Mat4d::Zero();
        if (skin_mats.empty()) {
          m = world[n];
        } else {
          double sum = 0;
          for (int k = 0; k < 4; ++k)
            sum += w[v * 4 + k];
          for (int k = 0; k < 4; ++k)
            m += w[v * 4 + k] / sum * skin_mats[size_t(j[v * 4 + k])];
        }
        out.push_back((m * p).head<3>());
      }
    }
  }
  return out;
}

/// Checks FK of every clip at keys {first, middle, last} of its densest sampler against the node
/// matrices the file defines there, and (when `mesh`) the posed vertices against skinning by
/// hand. Returns the number of (clip, key) pairs checked.
int check_clips_against_file(const std::string& rel, bool mesh) {
  const std::string path = data_path(rel);
  Asset a = load_gltf(path);
  RefGltf ref(path);
  const Skeleton& s = a.character.skeleton;
  const float h = a.character.height();
  int checked = 0;
  REQUIRE(ref.doc["animations"].size() == a.clips.size());
  for (size_t c = 0; c < a.clips.size(); ++c) {
    const Motion& m = a.clips[c];
    const json& anim = ref.doc["animations"][c];
    // Key times of the sampler with the most keys; checked at its first, middle, last key.
    std::vector<double> keys;
    for (const auto& smp : anim["samplers"]) {
      auto ts = ref.accessor(smp["input"]);
      if (ts.size() > keys.size()) keys = ts;
    }
    const double t0 = clip_start(ref, int(c));
    for (size_t key : {size_t(0), keys.size() / 2, keys.size() - 1}) {
      const double t = keys[key];
      bool ok = false;
      auto local = ref.locals(int(c), t, &ok);
      if (!ok) continue; // some channel has no key there: not evaluable by hand
      const double fpos = (t - t0) * m.fps;
      const int f = int(std::lround(fpos));
      if (std::abs(fpos - f) > 1e-3 || f >= m.frames) continue;
      auto world = ref.worlds(local);
      std::vector<Mat4> ours;
      forward_kinematics(s, m, f, ours);
      for (int j = 0; j < s.size(); ++j) {
        int node = ref.find_node(s.names[j]);
        REQUIRE(node >= 0);
        Mat4 diff = ours[j] - world[node].cast<float>();
        INFO(rel << " clip '" << m.name << "' key " << key << " joint " << s.names[j]);
        CHECK(diff.block<3, 1>(0, 3).norm() <= 1e-5f * h);
        CHECK(diff.block<3, 3>(0, 0).cwiseAbs().maxCoeff() <= 1e-4f);
      }
      if (mesh) {
        auto expect = skin_by_hand(ref, world);
        std::vector<Vec3> posed;
        pose_mesh(a.character, m, f, posed, nullptr);
        REQUIRE(posed.size() == expect.size());
        double worst = 0;
        for (size_t v = 0; v < posed.size(); ++v)
          worst = std::max(worst, (posed[v].cast<double>() - expect[v]).norm());
        INFO(rel << " clip '" << m.name << "' key " << key << " worst vertex error " << worst);
        CHECK(worst <= 1e-5 * h);
      }
      ++checked;
    }
  }
  return checked;
}

} // namespace

TEST_CASE("every shared glTF file loads as a valid character", "[io]") {
  REQUIRE_SHARED_DATA();
  auto files = shared_gltf_files();
  REQUIRE(files.size() >= 7);
  for (const auto& f : files) {
    INFO(f);
    Asset a = load_gltf(f);
    const Character& c = a.character;
    CHECK_NOTHROW(c.skeleton.validate());
    REQUIRE(c.has_mesh());
    const size_t nv = c.mesh.positions.size();
    CHECK(c.mesh.normals.size() == nv);
    CHECK(c.mesh.part.size() == nv);
    CHECK(c.skin.joints.size() == nv);
    CHECK(c.skin.inverse_bind.size() == size_t(c.skeleton.size()));
    for (size_t v = 0; v < nv; ++v) {
      CHECK(std::abs(c.mesh.normals[v].norm() - 1.0f) < 1e-4f);
      float sum = 0;
      for (float w : c.skin.weights[v])
        sum += w;
      CHECK(std::abs(sum - 1.0f) < 1e-5f);
    }
    for (const auto& clip : a.clips)
      CHECK_NOTHROW(clip.validate(c.skeleton));
    CHECK(c.height() > 0.5f);
  }
}

TEST_CASE("shared characters have the sizes their sources document", "[io]") {
  REQUIRE_SHARED_DATA();
  struct Expect {
    std::string file;
    int verts, tris, skin_joints;
    size_t clips;
    float height;
  };
  // Joint counts are the skin's joints; the skeleton adds their non-joint ancestors.
  const std::vector<Expect> expect = {
      {kCesium, 3273, 4672, 19, 1, 1.50f},
      {kMannequiny, 10366, 13932, 45, 10, 1.80f},
      {kBarbarian, 6050, 7123, 23, 0, 2.40f},
      {kMonk, 7198, 6714, 32, 11, 2.95f},
      {"characters/male_base_mesh/male_base_mesh.glb", 1226, 1804, 56, 0, 1.95f},
      {kKayKitMoves, 6675, 6916, 23, 11, 2.20f}};
  for (const auto& e : expect) {
    INFO(e.file);
    Asset a = load_gltf(data_path(e.file));
    RefGltf ref(data_path(e.file));
    CHECK(a.character.mesh.vertex_count() == e.verts);
    CHECK(a.character.mesh.triangle_count() == e.tris);
    CHECK(ref.doc["skins"][0]["joints"].size() == size_t(e.skin_joints));
    CHECK(a.character.skeleton.size() >= e.skin_joints);
    CHECK(a.clips.size() == e.clips);
    CHECK(a.character.height() == Approx(e.height).margin(0.02));
  }
}

TEST_CASE("LBS at the bind pose reproduces the bind mesh of every shared file", "[io]") {
  REQUIRE_SHARED_DATA();
  for (const auto& f : shared_gltf_files()) {
    INFO(f);
    Asset a = load_gltf(f);
    const Character& c = a.character;
    std::vector<Vec3> p, n;
    pose_mesh(c, Motion::rest_pose(c.skeleton, 1, 30), 0, p, &n);
    float worst = 0, worst_n = 0;
    for (int v = 0; v < c.mesh.vertex_count(); ++v) {
      worst = std::max(worst, (p[v] - c.mesh.positions[v]).norm());
      worst_n = std::max(worst_n, (n[v] - c.mesh.normals[v]).norm());
    }
    CHECK(worst <= 1e-5f * c.height());
    CHECK(worst_n <= 1e-4f);
  }
}

TEST_CASE("FK of glTF clips equals the node transforms the clips define", "[io]") {
  REQUIRE_SHARED_DATA();
  CHECK(check_clips_against_file(kCesium, false) >= 3);
  CHECK(check_clips_against_file(kMannequiny, false) >= 20);
  CHECK(check_clips_against_file(kMonk, false) >= 20);
  CHECK(check_clips_against_file(kKayKitMoves, false) >= 25);
}

TEST_CASE("posed glTF meshes equal skinning the file by hand", "[io]") {
  REQUIRE_SHARED_DATA();
  // CesiumMan: Z-up armature under two matrix nodes; mannequiny and Monk: node pose differs
  // from the bind pose; Monk: rigid head under the Head joint.
  CHECK(check_clips_against_file(kCesium, true) >= 3);
  CHECK(check_clips_against_file(kMannequiny, true) >= 20);
  CHECK(check_clips_against_file(kMonk, true) >= 20);
}

TEST_CASE("the skeleton keeps the joints' ancestors in topological order", "[io]") {
  REQUIRE_SHARED_DATA();
  Asset cesium = load_gltf(data_path(kCesium));
  const Skeleton& s = cesium.character.skeleton;
  REQUIRE(s.size() == 21);
  CHECK(s.names[0] == "Z_UP");
  CHECK(s.names[1] == "Armature");
  CHECK(s.parents[1] == 0);
  for (int j = 0; j < s.size(); ++j)
    CHECK(s.parents[j] < j);
  // The Z-up -> Y-up matrices are part of the skeleton: the head is above the pelvis in +Y.
  auto w = s.rest_world();
  int head = s.find("Skeleton_neck_joint_2"), pelvis = s.find("Skeleton_torso_joint_1");
  REQUIRE(head >= 0);
  REQUIRE(pelvis >= 0);
  CHECK(w[head](1, 3) - w[pelvis](1, 3) > 0.4f);
  // The mesh stands on y = 0 with +Y up.
  Vec3 mn, mx;
  cesium.character.mesh.bounds(mn, mx);
  CHECK(mn.y() == Approx(0.0f).margin(0.01));

  Asset mq = load_gltf(data_path(kMannequiny));
  CHECK(mq.character.skeleton.names[0] == "root");
  CHECK(mq.character.skeleton.find("pelvis") > 0);
}

TEST_CASE("the reference pose comes from the inverse bind matrices (T-pose, not node pose)",
          "[io]") {
  REQUIRE_SHARED_DATA();
  for (const auto& [file, upper, lower] :
       {std::tuple<std::string, std::string, std::string>{kMannequiny, "upperarm.l", "lowerarm.l"},
        {kMonk, "UpperArm.L", "LowerArm.L"}}) {
    INFO(file);
    Asset a = load_gltf(data_path(file));
    const Skeleton& s = a.character.skeleton;
    auto w = s.rest_world();
    int u = s.find(upper), l = s.find(lower);
    REQUIRE(u >= 0);
    REQUIRE(l >= 0);
    Vec3 arm = w[l].block<3, 1>(0, 3) - w[u].block<3, 1>(0, 3);
    // Bind pose is a T-pose: the upper arm is horizontal (the node pose has it well down).
    CHECK(std::abs(arm.normalized().y()) < 0.1f);
    for (int j = 0; j < s.size(); ++j)
      CHECK((a.character.skin.inverse_bind[j] * w[j] - Mat4::Identity()).cwiseAbs().maxCoeff() <
            1e-4f);
    // The first clip frame (node semantics) is not the reference pose.
    REQUIRE(!a.clips.empty());
    std::vector<Mat4> posed;
    forward_kinematics(s, a.clips[0], 0, posed);
    Vec3 posed_arm = posed[l].block<3, 1>(0, 3) - posed[u].block<3, 1>(0, 3);
    CHECK(std::abs(posed_arm.normalized().y()) > 0.3f);
  }
}

TEST_CASE("a rigid mesh under a joint node is skinned to that joint", "[io]") {
  REQUIRE_SHARED_DATA();
  Asset a = load_gltf(data_path(kMonk));
  const Character& c = a.character;
  const int head = c.skeleton.find("Head");
  REQUIRE(head >= 0);
  auto it = std::find(c.mesh.part_names.begin(), c.mesh.part_names.end(), "Monk.001");
  REQUIRE(it != c.mesh.part_names.end());
  const int part = int(it - c.mesh.part_names.begin());
  int count = 0;
  for (int v = 0; v < c.mesh.vertex_count(); ++v) {
    if (c.mesh.part[v] != part) continue;
    ++count;
    CHECK(c.skin.joints[v][0] == head);
    CHECK(c.skin.weights[v][0] == 1.0f);
  }
  CHECK(count == 4620);
  // The head sits on top of the T-posed body.
  Vec3 mn, mx;
  c.mesh.bounds(mn, mx);
  float head_min = 1e9f;
  for (int v = 0; v < c.mesh.vertex_count(); ++v)
    if (c.mesh.part[v] == part) head_min = std::min(head_min, c.mesh.positions[v].y());
  CHECK(head_min > mn.y() + 0.5f * (mx.y() - mn.y()));
}

TEST_CASE("KayKit files with a different skin joint order map to the same joints", "[io]") {
  REQUIRE_SHARED_DATA();
  Asset b = load_gltf(data_path(kBarbarian));
  Asset m = load_gltf(data_path(kKayKitMoves));
  const Skeleton& sb = b.character.skeleton;
  const Skeleton& sm = m.character.skeleton;
  REQUIRE(sb.size() == sm.size());
  auto wb = sb.rest_world(), wm = sm.rest_world();
  for (int j = 0; j < sb.size(); ++j) {
    int k = sm.find(sb.names[j]);
    INFO(sb.names[j]);
    REQUIRE(k >= 0);
    CHECK((wb[j].block<3, 1>(0, 3) - wm[k].block<3, 1>(0, 3)).norm() < 1e-4f);
  }
  CHECK(b.character.mesh.part_names.size() == 7);
}

TEST_CASE("embedded, external-buffer and binary glTF load the same", "[io]") {
  TempDir dir;
  auto g = tiny_character();
  g.write_glb(dir.file("a.glb"));
  auto g2 = tiny_character();
  g2.write_gltf_embedded(dir.file("b.gltf"));
  auto g3 = tiny_character();
  g3.write_gltf_external(dir.file("c.gltf"), "c%20data.bin");
  // the uri is percent-encoded: the file on disk is "c data.bin"
  std::filesystem::rename(dir.file("c%20data.bin"), dir.file("c data.bin"));
  Asset a = load_gltf(dir.file("a.glb"));
  for (const auto& other : {dir.file("b.gltf"), dir.file("c.gltf")}) {
    INFO(other);
    Asset b = load_gltf(other);
    REQUIRE(b.character.mesh.vertex_count() == a.character.mesh.vertex_count());
    for (int v = 0; v < a.character.mesh.vertex_count(); ++v)
      CHECK(b.character.mesh.positions[v] == a.character.mesh.positions[v]);
    REQUIRE(b.clips.size() == 1);
    CHECK(b.clips[0].rotations == a.clips[0].rotations);
  }
  // The tiny character: two joints, the mesh in the bind pose, a clip bending the child.
  const Character& c = a.character;
  REQUIRE(c.skeleton.size() == 2);
  CHECK(c.skeleton.names[1] == "child");
  CHECK(c.mesh.triangle_count() == 3);
  CHECK(c.mesh.positions[4].isApprox(Vec3(0, 2, 0)));
  const Motion& m = a.clips[0];
  CHECK(m.name == "bend");
  CHECK(m.fps == 24.0f); // keys at 0, 0.5, 1 s lie on the 24 fps grid
  CHECK(m.frames == 25);
  CHECK(m.scales.empty());
  std::vector<Mat4> w;
  forward_kinematics(c.skeleton, m, 12, w); // t = 0.5 s: child rotated 90 degrees about z
  std::vector<Vec3> posed;
  pose_mesh(c, m, 12, posed, nullptr);
  CHECK(posed[4].isApprox(Vec3(-1, 1, 0), 1e-5f));
}

TEST_CASE("strips and fans become triangles; points are skipped with a warning", "[io]") {
  TempDir dir;
  auto g = tiny_character(true, false);
  // Same five vertices: a strip 0 1 2 3 4 and a fan 2 0 1 3, plus a points primitive.
  json base = g.doc["meshes"][0]["primitives"][0];
  json strip = base, fan = base, points = base;
  strip.erase("indices");
  strip["mode"] = 5;
  fan["indices"] = g.add(std::vector<uint16_t>{2, 0, 1, 3}, 5123, "SCALAR", 1);
  fan["mode"] = 6;
  points.erase("indices");
  points["mode"] = 0;
  g.doc["meshes"][0]["primitives"] = json::array({strip, fan, points});
  g.write_glb(dir.file("modes.glb"));
  Asset a = load_gltf(dir.file("modes.glb"));
  const Mesh& mesh = a.character.mesh;
  // strip 0 1 2 3 4 -> (0,1,2) (2,1,3) (2,3,4); fan 2 0 1 3 -> (2,0,1) (2,1,3); both offset.
  REQUIRE(mesh.triangle_count() == 5);
  CHECK(mesh.triangles[0] == std::array<uint32_t, 3>{0, 1, 2});
  CHECK(mesh.triangles[1] == std::array<uint32_t, 3>{2, 1, 3});
  CHECK(mesh.triangles[2] == std::array<uint32_t, 3>{2, 3, 4});
  CHECK(mesh.triangles[3] == std::array<uint32_t, 3>{7, 5, 6});
  CHECK(mesh.triangles[4] == std::array<uint32_t, 3>{7, 6, 8});
  CHECK(mesh.vertex_count() == 10);
  bool warned = false;
  for (const auto& w : a.warnings)
    warned |= w.find("points or lines") != std::string::npos;
  CHECK(warned);
  // Normals were computed (the file has none): vertices of triangles face +z or -z.
  for (const auto& t : mesh.triangles)
    for (uint32_t v : t)
      CHECK(std::abs(std::abs(mesh.normals[v].z()) - 1.0f) < 1e-5f);
}

TEST_CASE("STEP, CUBICSPLINE and per-channel key times are sampled as glTF defines", "[io]") {
  TempDir dir;
  auto g = tiny_character(true, false);
  // Translation of the child: STEP keys at 0 and 0.5 s. Rotation of the root: CUBICSPLINE
  // about z from 0 to 90 degrees over 1 s with zero tangents (smoothstep in the quaternion).
  // Scale of the child: LINEAR from 1 to 2 over 1 s, keys at 0 and 1.
  int in_step = g.floats({0.0f, 0.5f}, "SCALAR", 1);
  int out_step = g.floats({0, 1, 0, 0, 3, 0}, "VEC3", 3);
  int in_cubic = g.floats({0.0f, 1.0f}, "SCALAR", 1);
  const float s = std::sin(0.25f * float(M_PI)), c = std::cos(0.25f * float(M_PI));
  int out_cubic = g.floats({0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0,  // in, value, out of key 0
                            0, 0, 0, 0, 0, 0, s, c, 0, 0, 0, 0}, // key 1
                           "VEC4", 4);
  int out_scale = g.floats({1, 1, 1, 2, 2, 2}, "VEC3", 3);
  for (int acc : {in_step, in_cubic}) {
    g.doc["accessors"][acc]["min"] = {0.0};
    g.doc["accessors"][acc]["max"] = {acc == in_step ? 0.5 : 1.0};
  }
  g.doc["animations"] = json::array(
      {{{"samplers",
         json::array(
             {{{"input", in_step}, {"output", out_step}, {"interpolation", "STEP"}},
              {{"input", in_cubic}, {"output", out_cubic}, {"interpolation", "CUBICSPLINE"}},
              {{"input", in_cubic}, {"output", out_scale}}})},
        {"channels",
         json::array({{{"sampler", 0}, {"target", {{"node", 1}, {"path", "translation"}}}},
                      {{"sampler", 1}, {"target", {{"node", 0}, {"path", "rotation"}}}},
                      {{"sampler", 2}, {"target", {{"node", 1}, {"path", "scale"}}}},
                      // The mesh node is outside the skeleton: ignored, with a warning.
                      {{"sampler", 0}, {"target", {{"node", 2}, {"path", "translation"}}}}})}}});
  g.write_glb(dir.file("interp.glb"));
  Asset a = load_gltf(dir.file("interp.glb"));
  REQUIRE(a.clips.size() == 1);
  const Motion& m = a.clips[0];
  CHECK(m.name == "clip 0");
  CHECK(m.joints == 2);
  bool warned = false;
  for (const auto& w : a.warnings)
    warned |= w.find("outside the skeleton") != std::string::npos;
  CHECK(warned);
  REQUIRE(m.fps == 24.0f);
  REQUIRE(m.frames == 25);
  REQUIRE(!m.scales.empty());
  for (int f = 0; f < m.frames; ++f) {
    const double t = f / 24.0;
    INFO("frame " << f);
    // STEP: holds the previous key.
    CHECK(m.translation(f, 1).y() == (t < 0.5 - 1e-9 ? 1.0f : 3.0f));
    // CUBICSPLINE with zero tangents: p = (2u^3 - 3u^2 + 1) q0 + (-2u^3 + 3u^2) q1, normalized.
    const double h = -2 * t * t * t + 3 * t * t;
    Eigen::Vector4d q = (1 - h) * Eigen::Vector4d(0, 0, 0, 1) + h * Eigen::Vector4d(0, 0, s, c);
    q.normalize();
    CHECK(std::abs(m.rotation(f, 0).z() - float(q[2])) < 1e-6f);
    CHECK(std::abs(m.rotation(f, 0).w() - float(q[3])) < 1e-6f);
    // LINEAR scale.
    CHECK(m.scale(f, 1).x() == Approx(1 + t).margin(1e-6));
  }
}

TEST_CASE("frame rates are detected from key spacing", "[io]") {
  auto grid = [](double rate, int n, double t0 = 0) {
    std::vector<double> t;
    for (int i = 0; i < n; ++i)
      t.push_back(t0 + i / rate);
    return t;
  };
  CHECK(gltf::detect_fps(grid(30, 40)) == 30.0f);
  CHECK(gltf::detect_fps(grid(24, 48, 1.0 / 24)) == 24.0f);
  CHECK(gltf::detect_fps(grid(60, 100)) == 60.0f);
  CHECK(gltf::detect_fps(grid(120, 100)) == 120.0f);
  CHECK(gltf::detect_fps(grid(240, 100)) == 120.0f);
  CHECK(gltf::detect_fps(grid(29.97, 100)) == 30.0f); // close to 30, off the grid
  // Keys baked at a low rate are on a higher rate's grid too: the spacing decides.
  CHECK(gltf::detect_fps(grid(15, 70)) == 15.0f);
  CHECK(gltf::detect_fps(grid(12, 56)) == 12.0f);
  CHECK(gltf::detect_fps(grid(20, 93)) == 20.0f);
  CHECK(gltf::detect_fps(grid(48, 93)) == 48.0f);
  CHECK(gltf::detect_fps(grid(10, 5)) == 10.0f);
  // Curve keys on twos (CUBICSPLINE at 24 fps, keyed every other frame) are sampled at 24.
  CHECK(gltf::detect_fps(grid(12, 25), true) == 24.0f);
  CHECK(gltf::detect_fps(grid(30, 40), true) == 30.0f);
  // An animator's sparse keys: sampled at a film rate whose grid holds them.
  CHECK(gltf::detect_fps({0.0, 0.5, 1.0, 2.0}) == 24.0f);
  CHECK(gltf::detect_fps({0.0, 0.2, 1.4, 3.0}) == 25.0f);
  CHECK(gltf::detect_fps({0.0, 0.013, 0.031, 0.05}) == 30.0f);
  CHECK(gltf::detect_fps({0.0}) == 30.0f);
  CHECK(gltf::detect_fps({}) == 30.0f);
}
