// The planar shadow's coarse triangles (shadow_proxy.h): far fewer than the mesh's, and the same
// silhouette on the floor, in the bind pose and when the limbs move apart. No GL.
#include "engine/core/kinematics.h"
#include "engine/render/compose.h"
#include "engine/render/shadow_proxy.h"
#include "engine/render/stand_in.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <vector>

using namespace tactile;
using namespace tactile::render;

namespace {

using Triangles = std::vector<std::array<uint32_t, 3>>;

// The cells of an n x n grid over [lo, hi] (x, z) covered by the triangles seen from above.
std::vector<uint8_t> footprint(const std::vector<Vec3>& pos, const Triangles& tris, Vec3 lo,
                               Vec3 hi, int n) {
  std::vector<uint8_t> cover(size_t(n) * size_t(n), 0);
  const float sx = float(n) / (hi.x() - lo.x()), sz = float(n) / (hi.z() - lo.z());
  for (const auto& t : tris) {
    float px[3], pz[3];
    for (int k = 0; k < 3; ++k) {
      px[k] = (pos[t[size_t(k)]].x() - lo.x()) * sx;
      pz[k] = (pos[t[size_t(k)]].z() - lo.z()) * sz;
    }
    const float area = (px[1] - px[0]) * (pz[2] - pz[0]) - (px[2] - px[0]) * (pz[1] - pz[0]);
    if (area == 0) continue;
    const int x0 = std::max(0, int(std::min({px[0], px[1], px[2]})));
    const int x1 = std::min(n - 1, int(std::max({px[0], px[1], px[2]})));
    const int z0 = std::max(0, int(std::min({pz[0], pz[1], pz[2]})));
    const int z1 = std::min(n - 1, int(std::max({pz[0], pz[1], pz[2]})));
    for (int z = z0; z <= z1; ++z)
      for (int x = x0; x <= x1; ++x) {
        const float cx = float(x) + 0.5f, cz = float(z) + 0.5f;
        bool inside = true;
        for (int k = 0; k < 3 && inside; ++k) {
          const int a = k, b = (k + 1) % 3;
          const float e = (px[b] - px[a]) * (cz - pz[a]) - (cx - px[a]) * (pz[b] - pz[a]);
          inside = area > 0 ? e >= 0 : e <= 0;
        }
        if (inside) cover[size_t(z) * size_t(n) + size_t(x)] = 1;
      }
  }
  return cover;
}

double iou(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  size_t both = 0, any = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    both += a[i] && b[i];
    any += a[i] || b[i];
  }
  return any ? double(both) / double(any) : 1.0;
}

} // namespace

TEST_CASE("shadow proxy: far fewer triangles, same floor silhouette in motion", "[render]") {
  const Character c = make_test_figure(1.8f, 20000);
  const Triangles proxy = shadow_proxy_triangles(c.mesh, c.skin);
  INFO("mesh " << c.mesh.triangle_count() << " triangles, proxy " << proxy.size());
  CHECK(proxy.size() * 3 < c.mesh.triangles.size());
  for (const auto& t : proxy)
    for (uint32_t i : t)
      REQUIRE(i < uint32_t(c.mesh.vertex_count()));

  // Bind pose and walking poses (legs and arms apart): footprints agree.
  const Motion m = make_test_motion(c.skeleton, 40, 30);
  std::vector<Transform> local;
  std::vector<Mat4> world, skin;
  std::vector<Vec3> pos;
  for (int f : {-1, 5, 12, 25}) {
    if (f < 0) {
      pos = c.mesh.positions;
    } else {
      sample_pose(c.skeleton, &m, f / 30.0, local);
      forward_kinematics(c.skeleton, local, world);
      skinning_matrices(c.skin, world, skin);
      skin_mesh(c.mesh, c.skin, skin, pos, nullptr);
    }
    Vec3 lo = pos[0], hi = pos[0];
    for (const Vec3& p : pos) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const auto full = footprint(pos, c.mesh.triangles, lo, hi, 160);
    const auto coarse = footprint(pos, proxy, lo, hi, 160);
    INFO("frame " << f << " footprint IoU " << iou(full, coarse));
    CHECK(iou(full, coarse) > 0.93);
  }
}

TEST_CASE("shadow proxy: degenerate input keeps its own triangles", "[render]") {
  const Character small = make_test_figure(1.8f, 300);
  CHECK(shadow_proxy_triangles(small.mesh, small.skin, 0) == small.mesh.triangles);
  Mesh flat;
  flat.positions = {Vec3(0, 0, 0), Vec3(0, 0, 0), Vec3(0, 0, 0)};
  flat.triangles = {{0, 1, 2}};
  CHECK(shadow_proxy_triangles(flat, Skin{}) == flat.triangles);
  CHECK(shadow_proxy_triangles(Mesh{}, Skin{}).empty());
}
