// CollisionDetector (Embree user geometry + rtcCollide + exact tests): analytic cases, the
// shared-vertex skip, group restriction, separate parts, proximity, and agreement with brute
// force.
#include "engine/core/error.h"
#include "engine/geometry/collision.h"
#include "tests/geometry/meshes.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

using namespace tactile;
using tactile::test::append_part;
using tactile::test::make_box;
using tactile::test::make_icosphere;
using tactile::test::make_plane;

namespace {

std::vector<TrianglePair> brute_force(const Mesh& m) {
  std::vector<TrianglePair> out;
  for (uint32_t a = 0; a < uint32_t(m.triangle_count()); ++a)
    for (uint32_t b = a + 1; b < uint32_t(m.triangle_count()); ++b) {
      const auto &ta = m.triangles[a], &tb = m.triangles[b];
      bool shared = false;
      for (uint32_t i : ta)
        for (uint32_t j : tb)
          shared |= (i == j) || m.positions[i] == m.positions[j];
      if (shared) continue;
      const auto& p = m.positions;
      if (triangles_intersect(p[ta[0]], p[ta[1]], p[ta[2]], p[tb[0]], p[tb[1]], p[tb[2]]))
        out.push_back({a, b});
    }
  return out;
}

std::vector<TrianglePair> detect(const Mesh& m) {
  CollisionDetector d(m);
  d.update(m.positions);
  return d.intersecting();
}

} // namespace

TEST_CASE("collision: two overlapping boxes give the known triangle pairs", "[geometry]") {
  // Box B pokes through the x = 1 face of box A; nothing else touches.
  Mesh m = make_box({0, 0, 0}, {1, 1, 1});
  append_part(m, make_box({0.5f, 0.25f, 0.25f}, {1.5f, 0.75f, 0.75f}));
  std::vector<TrianglePair> found = detect(m);
  REQUIRE(found == brute_force(m));
  // A's triangles: exactly the two of its x = 1 face (triangles 2 and 3); B's: its four side
  // faces y = 0.25, y = 0.75, z = 0.25, z = 0.75 (triangles 12 + 4 .. 12 + 11).
  std::set<uint32_t> a_side, b_side;
  for (const auto& p : found)
    a_side.insert(p.first), b_side.insert(p.second);
  CHECK(a_side == std::set<uint32_t>{2, 3});
  CHECK(b_side == std::set<uint32_t>{16, 17, 18, 19, 20, 21, 22, 23});
  // Each of A's face triangles is crossed by all four sides of B (the square section at x = 1
  // straddles the face's diagonal), each side crossing through one or both of its triangles.
  for (const auto& p : found)
    CHECK(p.first < 12);
  CHECK(found.size() >= 8);
  // Moving B away: no pair.
  for (size_t v = 8; v < 16; ++v)
    m.positions[v].x() += 1.0f;
  CollisionDetector d(m);
  d.update(m.positions);
  CHECK(d.intersecting().empty());
}

TEST_CASE("collision: collapsed triangles (a part scaled to 0) take part in no query",
          "[geometry]") {
  // Two overlapping boxes (the pairs of the test above), and a sphere elsewhere.
  Mesh m = make_box({0, 0, 0}, {1, 1, 1});
  append_part(m, make_box({0.5f, 0.25f, 0.25f}, {1.5f, 0.75f, 0.75f}));
  const size_t sphere_first = m.positions.size();
  append_part(m, make_icosphere({5, 0, 0}, 0.5f, 3));
  CollisionDetector d(m);
  std::vector<Vec3> posed = m.positions;
  d.update(posed);
  const size_t boxes = d.intersecting().size();
  REQUIRE(boxes >= 8);
  // The sphere scaled to a point (a hidden part): without the rule every pair of its
  // triangles would intersect there.
  for (size_t v = sphere_first; v < posed.size(); ++v)
    posed[v] = Vec3(5, 0, 0);
  d.update(posed);
  CHECK(d.intersecting().size() == boxes);
  CHECK(d.near_triangles(0.01f).size() == d.intersecting().size());
  // Scaled to 2 % it is still a surface: small, but its triangles do not overlap.
  for (size_t v = sphere_first; v < posed.size(); ++v)
    posed[v] = Vec3(5, 0, 0) + 0.02f * (m.positions[v] - Vec3(5, 0, 0));
  d.update(posed);
  CHECK(d.intersecting().size() == boxes);
  // The whole mesh at one point: nothing.
  std::fill(posed.begin(), posed.end(), Vec3(1, 2, 3));
  d.update(posed);
  CHECK(d.intersecting().empty());
  CHECK(d.near_triangles(0.1f).empty());
  // A box collapsed onto the face of the other reports nothing either.
  posed = m.positions;
  for (size_t v = 8; v < 16; ++v)
    posed[v] = Vec3(1, 0.5f, 0.5f);
  d.update(posed);
  CHECK(d.intersecting().empty());
}

TEST_CASE("collision: excluded pairs are neither tested nor reported", "[geometry]") {
  Mesh m = make_box({0, 0, 0}, {1, 1, 1});
  append_part(m, make_box({0.5f, 0.25f, 0.25f}, {1.5f, 0.75f, 0.75f}));
  CollisionDetector d(m);
  d.update(m.positions);
  const std::vector<TrianglePair> all = d.intersecting();
  REQUIRE(all.size() >= 8);
  const size_t tests_all = d.last_stats().exact_tests;
  // Exclude every other pair, given reversed and twice.
  std::vector<TrianglePair> drop, keep;
  for (size_t i = 0; i < all.size(); ++i)
    (i % 2 ? drop : keep).push_back(all[i]);
  std::vector<TrianglePair> given;
  for (const auto& p : drop)
    given.push_back({p.second, p.first}), given.push_back(p);
  d.set_excluded_pairs(given);
  CHECK(d.excluded_pair_count() == drop.size());
  CHECK(d.intersecting() == keep);
  CHECK(d.last_stats().exact_tests == tests_all - drop.size());
  for (const auto& n : d.near_triangles(0.01f))
    CHECK_FALSE(std::binary_search(drop.begin(), drop.end(), n.pair));
  d.set_excluded_pairs({});
  CHECK(d.intersecting() == all);
  CHECK_THROWS_AS(d.set_excluded_pairs({{0, uint32_t(m.triangle_count())}}), Error);
}

TEST_CASE("collision: a sphere pushed through a plane intersects along the expected ring",
          "[geometry]") {
  const float radius = 1.0f, centre_y = 0.3f;
  Mesh m = make_plane(1.5f, 40);
  append_part(m, make_icosphere({0, centre_y, 0}, radius, 3));
  const uint32_t plane_tris = 40 * 40 * 2;
  std::vector<TrianglePair> found = detect(m);
  REQUIRE(found == brute_force(m));
  const float ring = std::sqrt(radius * radius - centre_y * centre_y);
  // Every pair is plane x sphere; the sphere triangles straddle y = 0; the plane triangles lie
  // within an edge length of the ring; the ring is closed (every 30-degree sector is hit).
  std::set<uint32_t> sphere_tris;
  std::vector<int> sectors(12, 0);
  const float plane_edge = 3.0f / 40 * std::sqrt(2.0f), sphere_edge = 0.16f;
  for (const auto& p : found) {
    REQUIRE(p.first < plane_tris);
    REQUIRE(p.second >= plane_tris);
    sphere_tris.insert(p.second);
    float rmin = 1e9f, rmax = 0;
    for (uint32_t v : m.triangles[p.first]) {
      float r = std::hypot(m.positions[v].x(), m.positions[v].z());
      rmin = std::min(rmin, r), rmax = std::max(rmax, r);
    }
    CHECK(rmin <= ring + sphere_edge);
    CHECK(rmax >= ring - sphere_edge - plane_edge);
    const Vec3& c = m.positions[m.triangles[p.second][0]];
    float angle = std::atan2(c.z(), c.x()) + float(M_PI);
    sectors[std::min(11, int(angle / (2 * M_PI) * 12))]++;
  }
  for (uint32_t t : sphere_tris) {
    float ymin = 1e9f, ymax = -1e9f;
    for (uint32_t v : m.triangles[t])
      ymin = std::min(ymin, m.positions[v].y()), ymax = std::max(ymax, m.positions[v].y());
    CHECK(ymin <= 0.0f);
    CHECK(ymax >= 0.0f);
  }
  for (int s : sectors)
    CHECK(s > 0);
  // Every sphere triangle that strictly straddles the plane is found.
  size_t straddling = 0;
  for (uint32_t t = plane_tris; t < uint32_t(m.triangle_count()); ++t) {
    float ymin = 1e9f, ymax = -1e9f;
    for (uint32_t v : m.triangles[t])
      ymin = std::min(ymin, m.positions[v].y()), ymax = std::max(ymax, m.positions[v].y());
    straddling += ymin < 0 && ymax > 0;
  }
  CHECK(sphere_tris.size() == straddling);
}

TEST_CASE("collision: pairs sharing a vertex are skipped, welded seams included", "[geometry]") {
  // Two triangles that cross each other away from a shared vertex 0.
  Mesh m;
  m.positions = {{0, 0, 0}, {2, -1, 0}, {2, 1, 0}, {2, 0, -1}, {2, 0, 1}};
  m.triangles = {{0, 1, 2}, {0, 3, 4}};
  m.part.assign(5, 0);
  CHECK(detect(m).empty());
  // The same geometry with vertex 0 duplicated (a seam copy at the same position): skipped.
  m.positions.push_back({0, 0, 0});
  m.triangles[1] = {5, 3, 4};
  m.part.push_back(0);
  CHECK(detect(m).empty());
  // Moved off the shared point by a little: now a real crossing, reported.
  m.positions[5] = {-0.1f, 0, 0};
  CHECK(detect(m) == std::vector<TrianglePair>{{0, 1}});
}

TEST_CASE("collision: group restriction", "[geometry]") {
  // Boxes 0 and 1 overlap, boxes 1 and 2 overlap, box 3 overlaps box 0 but has group -1.
  Mesh m = make_box({0, 0, 0}, {1, 1, 1});
  append_part(m, make_box({0.5f, 0.2f, 0.2f}, {1.5f, 0.8f, 0.8f}));
  append_part(m, make_box({1.3f, 0.3f, 0.3f}, {2.2f, 0.7f, 0.7f}));
  append_part(m, make_box({-0.5f, 0.3f, 0.3f}, {0.4f, 0.7f, 0.7f}));
  std::vector<int> groups;
  for (int t = 0; t < m.triangle_count(); ++t)
    groups.push_back(t / 12 == 3 ? -1 : t / 12);
  auto box_of = [](uint32_t t) { return int(t / 12); };
  {
    CollisionDetector all(m.positions, m.triangles, groups);
    all.update(m.positions);
    std::set<std::pair<int, int>> boxes;
    for (const auto& p : all.intersecting())
      boxes.insert({box_of(p.first), box_of(p.second)});
    CHECK(boxes == std::set<std::pair<int, int>>{{0, 1}, {1, 2}});
  }
  GroupFilter only01(3);
  only01.allow(0, 1);
  CollisionDetector d(m.positions, m.triangles, groups, only01);
  d.update(m.positions);
  std::vector<TrianglePair> found = d.intersecting();
  REQUIRE_FALSE(found.empty());
  for (const auto& p : found) {
    CHECK(box_of(p.first) == 0);
    CHECK(box_of(p.second) == 1);
  }
  GroupFilter only12(3);
  only12.allow(2, 1);
  d.set_filter(only12);
  found = d.intersecting();
  REQUIRE_FALSE(found.empty());
  for (const auto& p : found) {
    CHECK(box_of(p.first) == 1);
    CHECK(box_of(p.second) == 2);
  }
  // Without the filter, the ungrouped box 3 would hit box 0.
  CHECK_FALSE(brute_force(m).empty());
}

TEST_CASE("collision: separate closed meshes of one character (parts)", "[geometry]") {
  Mesh m = make_icosphere({0, 0, 0}, 1.0f, 3);
  append_part(m, make_icosphere({1.5f, 0, 0}, 1.0f, 3));
  const uint32_t first = uint32_t(make_icosphere({0, 0, 0}, 1.0f, 3).triangle_count());
  std::vector<TrianglePair> found = detect(m);
  REQUIRE(found == brute_force(m));
  REQUIRE_FALSE(found.empty());
  // All pairs are across the parts (each closed sphere has no self-intersection), and the
  // intersection curve is the circle x = 0.75, radius sqrt(1 - 0.75^2).
  for (const auto& p : found) {
    CHECK(p.first < first);
    CHECK(p.second >= first);
    const Vec3& v = m.positions[m.triangles[p.first][0]];
    CHECK(std::abs(v.x() - 0.75f) < 0.2f);
  }
}

TEST_CASE("collision: agrees with brute force on a random triangle soup", "[geometry]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0, 1), small(-0.08f, 0.08f);
  Mesh m;
  for (int t = 0; t < 600; ++t) {
    Vec3 c(u(rng), u(rng), u(rng));
    for (int k = 0; k < 3; ++k)
      m.positions.push_back(c + Vec3(small(rng), small(rng), small(rng)));
    m.triangles.push_back({uint32_t(3 * t), uint32_t(3 * t + 1), uint32_t(3 * t + 2)});
  }
  m.part.assign(m.positions.size(), 0);
  std::vector<TrianglePair> expected = brute_force(m);
  CollisionDetector d(m);
  d.update(m.positions);
  REQUIRE(d.intersecting() == expected);
  CHECK(expected.size() > 20);
  // Proximity: every pair found at 0.02 has an exact distance below it, and brute force agrees.
  std::vector<NearTrianglePair> near = d.near_triangles(0.02f);
  std::vector<TrianglePair> near_expected;
  for (uint32_t a = 0; a < 600; ++a)
    for (uint32_t b = a + 1; b < 600; ++b) {
      const auto& p = m.positions;
      if (triangle_distance(p[3 * a], p[3 * a + 1], p[3 * a + 2], p[3 * b], p[3 * b + 1],
                            p[3 * b + 2]) < 0.02f)
        near_expected.push_back({a, b});
    }
  std::vector<TrianglePair> near_pairs;
  for (const auto& n : near) {
    near_pairs.push_back(n.pair);
    CHECK(n.distance < 0.02f);
    CHECK((n.point_first - n.point_second).norm() == Approx(n.distance).margin(1e-5));
  }
  CHECK(near_pairs == near_expected);
  CHECK(near_expected.size() > expected.size());
  // The intersection query after a proximity query (reusing the inflated BVH) is unchanged.
  CHECK(d.intersecting() == expected);
  // New positions: the answer follows.
  for (auto& p : m.positions)
    p *= 2.0f;
  d.update(m.positions);
  CHECK(d.intersecting() == brute_force(m));
}

TEST_CASE("collision: a soup of body-sized triangles is refused instead of tested for minutes",
          "[geometry]") {
  // 8000 triangles each spanning the volume: nearly every pair of boxes overlaps (32 million
  // pairs; a 20k-triangle body in a bad pose has a few hundred thousand). A retarget onto such
  // a file ran for minutes per frame.
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(0, 1);
  Mesh m;
  for (int t = 0; t < 8000; ++t) {
    for (int k = 0; k < 3; ++k)
      m.positions.push_back(Vec3(u(rng), u(rng), u(rng)));
    m.triangles.push_back({uint32_t(3 * t), uint32_t(3 * t + 1), uint32_t(3 * t + 2)});
  }
  m.part.assign(m.positions.size(), 0);
  CollisionDetector d(m);
  d.update(m.positions);
  CHECK_THROWS_WITH(d.intersecting(), Catch::Contains("overlap far more than a body surface"));
  // Shrunk to small scattered triangles the same mesh is an ordinary query again.
  for (int t = 0; t < 8000; ++t) {
    const Vec3 c = m.positions[size_t(3 * t)];
    for (int k = 0; k < 3; ++k)
      m.positions[size_t(3 * t + k)] = c + 0.01f * (m.positions[size_t(3 * t + k)] - c);
  }
  d.update(m.positions);
  CHECK_NOTHROW(d.intersecting());
}

TEST_CASE("collision: proximity of surfaces that touch without intersecting", "[geometry]") {
  // Two parallel grids 0.01 apart (a hand resting on a hip, schematically).
  Mesh m = make_plane(0.5f, 10, 0.0f);
  append_part(m, make_plane(0.5f, 10, 0.01f));
  CollisionDetector d(m);
  d.update(m.positions);
  CHECK(d.intersecting().empty());
  CHECK(d.near_triangles(0.005f).empty());
  std::vector<NearTrianglePair> near = d.near_triangles(0.02f);
  REQUIRE_FALSE(near.empty());
  for (const auto& n : near)
    CHECK(n.distance == Approx(0.01f).margin(1e-6));
  std::vector<NearVertexPair> verts = d.near_vertices(0.02f);
  // Every vertex of the lower grid pairs with the one right above it (and no closer pair).
  const uint32_t per = 11 * 11;
  std::set<std::pair<uint32_t, uint32_t>> above;
  for (const auto& v : verts) {
    CHECK(v.distance < 0.02f);
    CHECK(v.first < per);
    CHECK(v.second >= per);
    if (v.second == v.first + per) above.insert({v.first, v.second});
  }
  CHECK(above.size() == per);
  CHECK(d.near_vertices(0.005f).empty());
}

TEST_CASE("collision: bad input", "[geometry]") {
  Mesh m = make_box({0, 0, 0}, {1, 1, 1});
  Mesh bad = m;
  bad.triangles[3][1] = 99;
  CHECK_THROWS_AS(CollisionDetector(bad), Error);
  CHECK_THROWS_AS(CollisionDetector(m.positions, m.triangles, std::vector<int>{0, 1}), Error);
  CHECK_THROWS_AS(
      CollisionDetector(m.positions, m.triangles, std::vector<int>(12, 3), GroupFilter(2)), Error);
  CollisionDetector d(m);
  CHECK_THROWS_AS(d.intersecting(), Error); // no positions yet
  std::vector<Vec3> p = m.positions;
  p[2].y() = std::nanf("");
  CHECK_THROWS_AS(d.update(p), Error);
  d.update(m.positions);
  CHECK_THROWS_AS(d.near_triangles(-1.0f), Error);
  CHECK(d.intersecting().empty()); // a closed box does not intersect itself
  GroupFilter f(2);
  CHECK_THROWS_AS(f.allow(0, 2), Error);
}
