// Exact triangle-triangle intersection and distance against hand cases and an independent
// separating-axis oracle.
#include "engine/geometry/collision.h"

#include <catch2/catch.hpp>

#include <random>

using namespace tactile;

namespace {

// Separating axis test for two triangles in general position (an independent oracle): the
// candidate axes are both normals, the 9 edge-edge cross products and, for the coplanar case,
// the in-plane edge normals.
bool sat_intersect(const std::array<Vec3, 3>& a, const std::array<Vec3, 3>& b) {
  using D = Eigen::Vector3d;
  std::array<D, 3> A, B;
  for (int i = 0; i < 3; ++i)
    A[i] = a[i].cast<double>(), B[i] = b[i].cast<double>();
  std::vector<D> axes;
  D na = (A[1] - A[0]).cross(A[2] - A[0]), nb = (B[1] - B[0]).cross(B[2] - B[0]);
  axes.push_back(na);
  axes.push_back(nb);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      axes.push_back((A[(i + 1) % 3] - A[i]).cross(B[(j + 1) % 3] - B[j]));
  for (int i = 0; i < 3; ++i) {
    axes.push_back(na.cross(A[(i + 1) % 3] - A[i]));
    axes.push_back(nb.cross(B[(i + 1) % 3] - B[i]));
  }
  for (const D& ax : axes) {
    if (ax.squaredNorm() < 1e-20) continue;
    double amin = 1e300, amax = -1e300, bmin = 1e300, bmax = -1e300;
    for (int i = 0; i < 3; ++i) {
      amin = std::min(amin, ax.dot(A[i])), amax = std::max(amax, ax.dot(A[i]));
      bmin = std::min(bmin, ax.dot(B[i])), bmax = std::max(bmax, ax.dot(B[i]));
    }
    if (amax < bmin || bmax < amin) return false;
  }
  return true;
}

bool tri_tri(const std::array<Vec3, 3>& a, const std::array<Vec3, 3>& b) {
  return triangles_intersect(a[0], a[1], a[2], b[0], b[1], b[2]);
}

} // namespace

TEST_CASE("triangles_intersect: hand cases", "[geometry]") {
  const std::array<Vec3, 3> base = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  // Crossing: a vertical triangle through the interior.
  CHECK(tri_tri(base, {Vec3(0.2f, 0.2f, -1), Vec3(0.3f, 0.2f, 1), Vec3(0.2f, 0.3f, 1)}));
  // Above the plane: separated.
  CHECK_FALSE(tri_tri(base, {Vec3(0.2f, 0.2f, 0.1f), Vec3(0.3f, 0.2f, 1), Vec3(0.2f, 0.3f, 1)}));
  // Crossing the plane but outside the triangle.
  CHECK_FALSE(tri_tri(base, {Vec3(2, 2, -1), Vec3(3, 2, 1), Vec3(2, 3, 1)}));
  // Touching at a single vertex (closed triangles: counts).
  CHECK(tri_tri(base, {Vec3(1, 0, 0), Vec3(2, 0, 1), Vec3(2, 1, 1)}));
  // Touching along an edge from above.
  CHECK(tri_tri(base, {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.5f, 0, 1)}));
  // Coplanar overlapping, coplanar disjoint, coplanar containment.
  CHECK(tri_tri(base, {Vec3(0.5f, 0.5f, 0), Vec3(1.5f, 0.5f, 0), Vec3(0.5f, 1.5f, 0)}));
  CHECK(tri_tri(base, {Vec3(0.3f, 0.3f, 0), Vec3(0.4f, 0.3f, 0), Vec3(0.3f, 0.4f, 0)}));
  CHECK_FALSE(tri_tri(base, {Vec3(0.6f, 0.6f, 0), Vec3(1.5f, 0.6f, 0), Vec3(0.6f, 1.5f, 0)}));
  // Degenerate (segment) triangle piercing / missing the interior.
  CHECK(tri_tri(base, {Vec3(0.2f, 0.2f, -1), Vec3(0.2f, 0.2f, 1), Vec3(0.2f, 0.2f, 0.5f)}));
  CHECK_FALSE(tri_tri(base, {Vec3(0.8f, 0.8f, -1), Vec3(0.8f, 0.8f, 1), Vec3(0.8f, 0.8f, 0)}));
  // Point triangle on / off the surface.
  CHECK(tri_tri(base, {Vec3(0.25f, 0.25f, 0), Vec3(0.25f, 0.25f, 0), Vec3(0.25f, 0.25f, 0)}));
  CHECK_FALSE(tri_tri(
      base, {Vec3(0.25f, 0.25f, 0.1f), Vec3(0.25f, 0.25f, 0.1f), Vec3(0.25f, 0.25f, 0.1f)}));
}

TEST_CASE("triangles_intersect agrees with a separating-axis oracle", "[geometry]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1, 1);
  int hits = 0, n = 20000;
  for (int k = 0; k < n; ++k) {
    std::array<Vec3, 3> a, b;
    for (auto& v : a)
      v = Vec3(u(rng), u(rng), u(rng));
    Vec3 shift(u(rng), u(rng), u(rng));
    for (auto& v : b)
      v = Vec3(u(rng), u(rng), u(rng)) * 0.7f + shift;
    bool mine = tri_tri(a, b), oracle = sat_intersect(a, b);
    INFO("case " << k);
    REQUIRE(mine == oracle);
    REQUIRE(tri_tri(b, a) == mine);
    hits += mine;
  }
  // Both outcomes are well represented.
  CHECK(hits > n / 20);
  CHECK(hits < n * 19 / 20);
}

TEST_CASE("triangle_distance: known gaps and sampled minimum", "[geometry]") {
  const Vec3 a0(0, 0, 0), a1(1, 0, 0), a2(0, 1, 0);
  Vec3 pa, pb;
  // Parallel copy 0.25 above: distance 0.25.
  CHECK(triangle_distance(a0, a1, a2, a0 + Vec3(0, 0, 0.25f), a1 + Vec3(0, 0, 0.25f),
                          a2 + Vec3(0, 0, 0.25f), &pa, &pb) == Approx(0.25f).margin(1e-6));
  CHECK((pa - pb).norm() == Approx(0.25f).margin(1e-6));
  // Edge-to-edge: a segment-like triangle beyond the hypotenuse.
  float d = triangle_distance(a0, a1, a2, Vec3(1, 1, 0), Vec3(2, 1, 0), Vec3(1, 2, 0));
  CHECK(d == Approx(std::sqrt(0.5f)).epsilon(1e-6));
  // Crossing: 0.
  CHECK(triangle_distance(a0, a1, a2, Vec3(0.2f, 0.2f, -1), Vec3(0.3f, 0.2f, 1),
                          Vec3(0.2f, 0.3f, 1)) == 0.0f);
  // Random pairs: the distance is <= every sampled point distance and close to the sampled min.
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1, 1);
  for (int k = 0; k < 100; ++k) {
    std::array<Vec3, 3> a, b;
    for (auto& v : a)
      v = Vec3(u(rng), u(rng), u(rng));
    for (auto& v : b)
      v = Vec3(u(rng), u(rng), u(rng)) + Vec3(1.5f, 0, 0);
    float dist = triangle_distance(a[0], a[1], a[2], b[0], b[1], b[2], &pa, &pb);
    CHECK((pa - pb).norm() == Approx(dist).margin(1e-5));
    // The closest points lie on their triangles.
    CHECK(triangle_distance(a[0], a[1], a[2], pa, pa, pa) < 1e-5f);
    CHECK(triangle_distance(b[0], b[1], b[2], pb, pb, pb) < 1e-5f);
    // Barycentric grids on both triangles: the sampled minimum bounds the distance from above
    // (and the closest points being on the triangles bounds it from below).
    std::vector<Vec3> sa, sb;
    const int steps = 24;
    for (int i = 0; i <= steps; ++i)
      for (int j = 0; i + j <= steps; ++j) {
        float x = float(i) / steps, y = float(j) / steps;
        sa.push_back(a[0] + x * (a[1] - a[0]) + y * (a[2] - a[0]));
        sb.push_back(b[0] + x * (b[1] - b[0]) + y * (b[2] - b[0]));
      }
    float sampled = 1e30f;
    for (const Vec3& p : sa)
      for (const Vec3& q : sb)
        sampled = std::min(sampled, (p - q).norm());
    CHECK(dist <= sampled + 1e-5f);
  }
}

// Reported by the contacts helper: two triangles of a planar quad column (a cylinder mesh), in
// one plane, 1.4 cm apart across a parallel strip. The six float points lie exactly on two
// lines parallel to y, hence exactly in one plane, but the double orientation predicates of
// those points are rounding noise.
TEST_CASE("triangles_intersect: coplanar separated triangles of a quad strip", "[geometry]") {
  const Vec3 a0(-0.07f, 1.03775f, 0.121244f), a1(1.66948e-09f, 1.03775f, 0.14f),
      a2(1.66948e-09f, 1.052f, 0.14f);
  const Vec3 b0(-0.07f, 1.052f, 0.121244f), b1(1.66948e-09f, 1.06625f, 0.14f),
      b2(-0.07f, 1.06625f, 0.121244f);
  CHECK_FALSE(triangles_intersect(a0, a1, a2, b0, b1, b2));
  CHECK_FALSE(triangles_intersect(b0, b1, b2, a0, a1, a2));
  CHECK(triangle_distance(a0, a1, a2, b0, b1, b2) ==
        Approx(0.0142f * 0.07f / std::hypot(0.07f, 0.0142f)).epsilon(0.05));
  // The quad's own two triangles (sharing an edge) do meet.
  CHECK(triangles_intersect(a0, a1, a2, a0, a2, b0));
}

// Coplanar pairs in random tilted planes: points a u + b v + o with float rounding (so the
// predicates see noise, as on a real mesh); separated pairs (decided exactly in (a, b)
// coordinates, kept when not within 1e-4 of touching) must never be reported as intersecting.
TEST_CASE("triangles_intersect: coplanar pairs in tilted planes", "[geometry]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1, 1);
  auto in2d = [](const std::array<Eigen::Vector2d, 3>& a, const std::array<Eigen::Vector2d, 3>& b,
                 double& margin) {
    // Separating axis in 2D over the six edge normals: the largest gap (negative: overlap).
    double best = -1e300;
    for (int t = 0; t < 2; ++t) {
      const auto& P = t ? b : a;
      for (int i = 0; i < 3; ++i) {
        Eigen::Vector2d e = P[(i + 1) % 3] - P[i], n(-e.y(), e.x());
        n.normalize();
        double amin = 1e300, amax = -1e300, bmin = 1e300, bmax = -1e300;
        for (int k = 0; k < 3; ++k) {
          amin = std::min(amin, n.dot(a[k])), amax = std::max(amax, n.dot(a[k]));
          bmin = std::min(bmin, n.dot(b[k])), bmax = std::max(bmax, n.dot(b[k]));
        }
        best = std::max(best, std::max(bmin - amax, amin - bmax));
      }
    }
    margin = std::abs(best);
    return best < 0;
  };
  int tested = 0, hits = 0;
  for (int k = 0; k < 20000; ++k) {
    Eigen::Vector3d uu(u(rng), u(rng), u(rng)), vv(u(rng), u(rng), u(rng)),
        o(u(rng), u(rng), u(rng));
    uu.normalize();
    vv = (vv - vv.dot(uu) * uu).normalized();
    std::array<Eigen::Vector2d, 3> a2, b2;
    for (auto& p : a2)
      p = Eigen::Vector2d(u(rng), u(rng)) * 0.1;
    const Eigen::Vector2d shift(u(rng) * 0.2, u(rng) * 0.2);
    for (auto& p : b2)
      p = Eigen::Vector2d(u(rng), u(rng)) * 0.1 + shift;
    double margin = 0;
    const bool want = in2d(a2, b2, margin);
    if (margin < 1e-4) continue;
    std::array<Vec3, 3> a, b;
    for (int i = 0; i < 3; ++i) {
      a[i] = (o + a2[i].x() * uu + a2[i].y() * vv).cast<float>();
      b[i] = (o + b2[i].x() * uu + b2[i].y() * vv).cast<float>();
    }
    INFO("case " << k);
    // Float rounding moves the points off the plane by ~1e-8: overlapping pairs are then
    // nanometres apart or crossing, so either answer is exact; they must be that close.
    if (want)
      REQUIRE(triangle_distance(a[0], a[1], a[2], b[0], b[1], b[2]) < 1e-6f);
    else
      REQUIRE_FALSE(tri_tri(a, b));
    REQUIRE(tri_tri(b, a) == tri_tri(a, b));
    ++tested;
    hits += want;
  }
  CHECK(tested > 15000);
  CHECK(hits > tested / 20);
  CHECK(hits < tested * 19 / 20);
}

// Cylinders of straight quad columns (every column is planar), tilted and moved: every pair of
// triangles that share no vertex is intersecting exactly when their distance is zero (up to the
// float rounding of the points, 1e-6 here).
TEST_CASE("triangles_intersect: planar quad columns of tilted cylinders", "[geometry]") {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1, 1);
  int coplanar_pairs = 0;
  for (int trial = 0; trial < 6; ++trial) {
    const int rings = 6, seg = 10;
    const float r = 0.04f + 0.03f * u(rng), len = 0.3f;
    const Eigen::Quaternionf q = Eigen::Quaternionf(u(rng), u(rng), u(rng), u(rng)).normalized();
    const Vec3 o(u(rng), 1.0f + u(rng), u(rng));
    std::vector<Vec3> p;
    for (int i = 0; i < rings; ++i)
      for (int k = 0; k < seg; ++k) {
        const float a = 2.0f * float(M_PI) * k / seg;
        p.push_back(q * Vec3(r * std::cos(a), len * i / (rings - 1), r * std::sin(a)) + o);
      }
    std::vector<std::array<int, 3>> t;
    for (int i = 0; i + 1 < rings; ++i)
      for (int k = 0; k < seg; ++k) {
        int a = i * seg + k, b = i * seg + (k + 1) % seg;
        t.push_back({a, b, b + seg});
        t.push_back({a, b + seg, a + seg});
      }
    for (size_t i = 0; i < t.size(); ++i)
      for (size_t j = i + 1; j < t.size(); ++j) {
        bool shared = false;
        for (int x : t[i])
          for (int y : t[j])
            shared = shared || x == y;
        if (shared) continue;
        const auto &A = t[i], &B = t[j];
        const float d = triangle_distance(p[A[0]], p[A[1]], p[A[2]], p[B[0]], p[B[1]], p[B[2]]);
        const bool hit = triangles_intersect(p[A[0]], p[A[1]], p[A[2]], p[B[0]], p[B[1]], p[B[2]]);
        INFO("trial " << trial << " pair " << i << " " << j << " distance " << d);
        CHECK_FALSE(hit);
        CHECK(d > 1e-3f);
        coplanar_pairs += (i / 2) % seg == (j / 2) % seg;
      }
  }
  CHECK(coplanar_pairs > 100);
}
