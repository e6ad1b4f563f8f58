#include "engine/core/error.h"
#include "engine/core/kinematics.h"
#include "engine/core/model.h"
#include "tests/support.h"

using namespace tactile;

static Skeleton chain3() {
  Skeleton s;
  s.names = {"root", "a", "b"};
  s.parents = {-1, 0, 1};
  s.rest.resize(3);
  s.rest[1].translation = Vec3(0, 1, 0);
  s.rest[2].translation = Vec3(0, 1, 0);
  return s;
}

TEST_CASE("Transform round-trips through a matrix", "[core]") {
  Transform t;
  t.translation = Vec3(1, 2, 3);
  t.rotation = Quat(Eigen::AngleAxisf(0.7f, Vec3(1, 2, 3).normalized()));
  t.scale = Vec3(0.01f, 0.01f, 0.01f);
  Transform u = Transform::from_matrix(t.matrix());
  CHECK(u.translation.isApprox(t.translation, 1e-5f));
  CHECK(u.scale.isApprox(t.scale, 1e-5f));
  CHECK(std::abs(u.rotation.dot(t.rotation)) == Approx(1.0f).margin(1e-5));
}

TEST_CASE("FK of a chain rotates children about the parent", "[core]") {
  Skeleton s = chain3();
  Motion m = Motion::rest_pose(s, 1, 30);
  m.rotation(0, 1) = Quat(Eigen::AngleAxisf(float(M_PI / 2), Vec3::UnitZ()));
  std::vector<Mat4> w;
  forward_kinematics(s, m, 0, w);
  Vec3 tip = w[2].block<3, 1>(0, 3);
  CHECK(tip.isApprox(Vec3(-1, 1, 0), 1e-5f));
}

TEST_CASE("LBS at the bind pose reproduces the bind mesh", "[core]") {
  Character c;
  c.skeleton = chain3();
  c.mesh.positions = {Vec3(0.1f, 0.5f, 0), Vec3(0.1f, 1.5f, 0), Vec3(-0.1f, 1.8f, 0.2f)};
  c.mesh.triangles = {{0, 1, 2}};
  c.mesh.compute_normals();
  c.skin.joints = {{0, 1}, {1, 2}, {2}};
  c.skin.weights = {{0.5f, 0.5f}, {0.3f, 0.7f}, {1.0f}};
  c.skin.normalize();
  auto rw = c.skeleton.rest_world();
  for (auto& m : rw)
    c.skin.inverse_bind.push_back(m.inverse());
  std::vector<Vec3> p, n;
  pose_mesh(c, Motion::rest_pose(c.skeleton, 1, 30), 0, p, &n);
  for (int v = 0; v < 3; ++v) {
    CHECK(p[v].isApprox(c.mesh.positions[v], 1e-5f));
    CHECK(n[v].isApprox(c.mesh.normals[v], 1e-5f));
  }
}

TEST_CASE("Resampling keeps the duration and the end poses", "[core]") {
  Skeleton s = chain3();
  Motion m = Motion::rest_pose(s, 31, 30);
  for (int f = 0; f < 31; ++f)
    m.translation(f, 0) = Vec3(f / 30.0f, 0, 0);
  Motion r = resample(m, 60);
  CHECK(r.frames == 61);
  CHECK(r.duration() == Approx(m.duration()));
  CHECK(r.translation(60, 0).x() == Approx(1.0f));
  CHECK(r.translation(30, 0).x() == Approx(0.5f));
}

TEST_CASE("Skin normalisation rejects NaN weights", "[core]") {
  Skin s;
  s.joints = {{0}};
  s.weights = {{std::nanf("")}};
  CHECK_THROWS_AS(s.normalize(), Error);
}

TEST_CASE("a mesh without triangles, height or area is refused, naming the file", "[core]") {
  Character c;
  c.source_path = "body.glb";
  CHECK_NOTHROW(c.require_usable_mesh()); // no mesh: the caller decides
  c.mesh.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 2, 0)};
  CHECK_THROWS_WITH(c.require_usable_mesh(),
                    Catch::Contains("body.glb") && Catch::Contains("no triangles"));
  c.mesh.triangles = {{0, 2, 3}}; // collinear: zero area
  CHECK_THROWS_WITH(c.require_usable_mesh(), Catch::Contains("zero area"));
  c.mesh.triangles.push_back({0, 1, 2});
  CHECK_NOTHROW(c.require_usable_mesh());
  for (Vec3& p : c.mesh.positions)
    p.y() = 0.5f; // flat: no height
  CHECK_THROWS_WITH(c.require_usable_mesh(), Catch::Contains("no height"));
}
