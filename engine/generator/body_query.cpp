#include "engine/generator/body_query.h"

#include "engine/core/kinematics.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tactile::gen {

namespace {

Vec3 closest_on_segment(const Vec3& p, const Vec3& a, const Vec3& b, float& t) {
  Vec3 ab = b - a;
  float l2 = ab.squaredNorm();
  t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0f, 1.0f) : 0.0f;
  return a + t * ab;
}

} // namespace

Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, Vec3& bary) {
  const Vec3 n = (b - a).cross(c - a);
  const float n2 = n.squaredNorm();
  if (n2 > 1e-20f) {
    Vec3 q = p - n * ((p - a).dot(n) / n2);
    float u = (c - b).cross(q - b).dot(n) / n2;
    float v = (a - c).cross(q - c).dot(n) / n2;
    float w = 1 - u - v;
    if (u >= 0 && v >= 0 && w >= 0) {
      bary = Vec3(u, v, w);
      return q;
    }
  }
  // Outside (or degenerate): the nearest of the three edges.
  float t0, t1, t2;
  Vec3 e0 = closest_on_segment(p, a, b, t0), e1 = closest_on_segment(p, b, c, t1),
       e2 = closest_on_segment(p, c, a, t2);
  float d0 = (p - e0).squaredNorm(), d1 = (p - e1).squaredNorm(), d2 = (p - e2).squaredNorm();
  if (d0 <= d1 && d0 <= d2) {
    bary = Vec3(1 - t0, t0, 0);
    return e0;
  }
  if (d1 <= d2) {
    bary = Vec3(0, 1 - t1, t1);
    return e1;
  }
  bary = Vec3(t2, 0, 1 - t2);
  return e2;
}

BodyQuery::BodyQuery(const Character& c) : c_(&c) {
  const int nv = c.mesh.vertex_count();
  group_.assign(nv, -1);
  dominant_.assign(nv, 0);
  for (int v = 0; v < nv; ++v) {
    const auto& w = c.skin.weights[v];
    const auto& j = c.skin.joints[v];
    // Sum per joint (a joint may appear once only, but be safe).
    int best = j[0];
    float bw = -1;
    for (int k = 0; k < Skin::kMaxInfluences; ++k) {
      if (w[k] <= 0) continue;
      float s = 0;
      for (int q = 0; q < Skin::kMaxInfluences; ++q)
        if (j[q] == j[k]) s += w[q];
      if (s > bw || (s == bw && j[k] < best)) {
        bw = s;
        best = j[k];
      }
    }
    dominant_[v] = best;
    group_[v] = bw >= 0.5f ? best : -1;
  }
  tri_part_.resize(c.mesh.triangles.size());
  for (size_t t = 0; t < c.mesh.triangles.size(); ++t) {
    const auto& tr = c.mesh.triangles[t];
    int a = dominant_[tr[0]], b = dominant_[tr[1]], d = dominant_[tr[2]];
    tri_part_[t] = (b == d && b != a) ? b : a;
  }
  // Grid cell: about two mean edge lengths.
  double len = 0;
  for (const auto& tr : c.mesh.triangles)
    len += (c.mesh.positions[tr[0]] - c.mesh.positions[tr[1]]).norm();
  if (!c.mesh.triangles.empty())
    cell_ = std::max(0.005f, float(2.0 * len / c.mesh.triangles.size()));
  set_bind_pose();
}

float BodyQuery::weight(int v, int j) const {
  float s = 0;
  for (int k = 0; k < Skin::kMaxInfluences; ++k)
    if (c_->skin.weights[v][k] > 0 && c_->skin.joints[v][k] == j) s += c_->skin.weights[v][k];
  return s;
}

std::vector<char> BodyQuery::mask(const std::vector<int>& joints) const {
  std::vector<char> m(c_->skeleton.size(), 0);
  for (int j : joints)
    if (j >= 0 && j < int(m.size())) m[j] = 1;
  return m;
}

void BodyQuery::set_bind_pose() {
  pos_ = c_->mesh.positions;
  Mesh tmp;
  tmp.positions = pos_;
  tmp.triangles = c_->mesh.triangles;
  tmp.compute_normals();
  nrm_ = std::move(tmp.normals);
  build_grid();
}

void BodyQuery::set_pose(const std::vector<Mat4>& world) {
  skin(world);
  build_grid();
}

void BodyQuery::set_pose(const std::vector<Mat4>& world, const Vec3& lo, const Vec3& hi) {
  skin(world);
  build_grid(&lo, &hi);
}

void BodyQuery::set_pose_near(const std::vector<Mat4>& world, const std::vector<char>& groups,
                              float margin) {
  skin(world);
  Vec3 lo = Vec3::Constant(std::numeric_limits<float>::max()), hi = -lo;
  for (int v = 0; v < int(pos_.size()); ++v)
    if (group_[v] >= 0 && groups[group_[v]]) {
      lo = lo.cwiseMin(pos_[v]);
      hi = hi.cwiseMax(pos_[v]);
    }
  lo -= Vec3::Constant(margin);
  hi += Vec3::Constant(margin);
  build_grid(&lo, &hi);
}

void BodyQuery::skin(const std::vector<Mat4>& world) {
  std::vector<Mat4> skinning;
  skinning_matrices(c_->skin, world, skinning);
  Mesh bind = c_->mesh;
  bind.normals.clear(); // normals are recomputed from the posed faces below
  skin_mesh(bind, c_->skin, skinning, pos_, nullptr);
  Mesh tmp;
  tmp.positions = pos_;
  tmp.triangles = c_->mesh.triangles;
  tmp.compute_normals();
  nrm_ = std::move(tmp.normals);
}

uint64_t BodyQuery::key(int x, int y, int z) const {
  return (uint64_t(uint32_t(x + (1 << 20))) << 42) | (uint64_t(uint32_t(y + (1 << 20))) << 21) |
         uint64_t(uint32_t(z + (1 << 20)));
}

void BodyQuery::build_grid(const Vec3* focus_lo, const Vec3* focus_hi) {
  Vec3 mn = Vec3::Constant(std::numeric_limits<float>::max());
  for (const auto& p : pos_)
    mn = mn.cwiseMin(p);
  origin_ = mn - Vec3::Constant(cell_);
  cells_.clear();
  const auto& tris = c_->mesh.triangles;
  for (int t = 0; t < int(tris.size()); ++t) {
    Vec3 lo = pos_[tris[t][0]].cwiseMin(pos_[tris[t][1]]).cwiseMin(pos_[tris[t][2]]);
    Vec3 hi = pos_[tris[t][0]].cwiseMax(pos_[tris[t][1]]).cwiseMax(pos_[tris[t][2]]);
    if (focus_lo &&
        ((hi.array() < focus_lo->array()).any() || (lo.array() > focus_hi->array()).any()))
      continue;
    Eigen::Vector3i a = ((lo - origin_) / cell_).array().floor().cast<int>();
    Eigen::Vector3i b = ((hi - origin_) / cell_).array().floor().cast<int>();
    for (int x = a.x(); x <= b.x(); ++x)
      for (int y = a.y(); y <= b.y(); ++y)
        for (int z = a.z(); z <= b.z(); ++z)
          cells_.push_back({key(x, y, z), t});
  }
  std::sort(cells_.begin(), cells_.end());
}

BodyQuery::Hit BodyQuery::closest(const Vec3& p, const std::vector<char>& allowed,
                                  float radius) const {
  Hit best;
  float bd2 = radius * radius;
  const auto& tris = c_->mesh.triangles;
  Eigen::Vector3i a = ((p - Vec3::Constant(radius) - origin_) / cell_).array().floor().cast<int>();
  Eigen::Vector3i b = ((p + Vec3::Constant(radius) - origin_) / cell_).array().floor().cast<int>();
  for (int x = a.x(); x <= b.x(); ++x)
    for (int y = a.y(); y <= b.y(); ++y)
      for (int z = a.z(); z <= b.z(); ++z) {
        uint64_t k = key(x, y, z);
        auto it = std::lower_bound(cells_.begin(), cells_.end(), std::make_pair(k, -1));
        for (; it != cells_.end() && it->first == k; ++it) {
          int t = it->second;
          if (!allowed[tri_part_[t]]) continue;
          const auto& tr = tris[t];
          Vec3 bary;
          Vec3 q = closest_on_triangle(p, pos_[tr[0]], pos_[tr[1]], pos_[tr[2]], bary);
          float d2 = (p - q).squaredNorm();
          if (d2 < bd2 || (d2 == bd2 && best.found && t < best.triangle)) {
            bd2 = d2;
            best.found = true;
            best.triangle = t;
            best.point = q;
            best.normal = (bary.x() * nrm_[tr[0]] + bary.y() * nrm_[tr[1]] + bary.z() * nrm_[tr[2]])
                              .normalized();
          }
        }
      }
  if (best.found) {
    float d = std::sqrt(bd2);
    best.distance = (p - best.point).dot(best.normal) < 0 ? -d : d;
  }
  return best;
}

BodyQuery::Hit BodyQuery::raycast(const Vec3& o, const Vec3& dir_in,
                                  const std::vector<char>& allowed) const {
  Hit best;
  const Vec3 dir = dir_in.normalized();
  float bt = std::numeric_limits<float>::max();
  const auto& tris = c_->mesh.triangles;
  for (int t = 0; t < int(tris.size()); ++t) {
    if (!allowed[tri_part_[t]]) continue;
    const Vec3 &A = pos_[tris[t][0]], &B = pos_[tris[t][1]], &C = pos_[tris[t][2]];
    // Moller-Trumbore style: solve o + s dir = A + u (B - A) + v (C - A).
    Vec3 e1 = B - A, e2 = C - A;
    Vec3 pv = dir.cross(e2);
    float det = e1.dot(pv);
    if (std::abs(det) < 1e-12f) continue;
    Vec3 tv = o - A;
    float u = tv.dot(pv) / det;
    if (u < 0 || u > 1) continue;
    Vec3 qv = tv.cross(e1);
    float v = dir.dot(qv) / det;
    if (v < 0 || u + v > 1) continue;
    float s = e2.dot(qv) / det;
    if (s <= 0 || s >= bt) continue;
    bt = s;
    best.found = true;
    best.triangle = t;
    best.point = o + s * dir;
    best.normal =
        ((1 - u - v) * nrm_[tris[t][0]] + u * nrm_[tris[t][1]] + v * nrm_[tris[t][2]]).normalized();
    best.distance = s;
  }
  return best;
}

int BodyQuery::nearest_in_group(const Vec3& p, int g) const {
  int best = -1;
  float bd = std::numeric_limits<float>::max();
  for (int v = 0; v < int(pos_.size()); ++v) {
    if (group_[v] != g) continue;
    float d = (pos_[v] - p).squaredNorm();
    if (d < bd) {
      bd = d;
      best = v;
    }
  }
  return best;
}

float BodyQuery::max_depth(const std::vector<char>& probe, const std::vector<char>& into,
                           float radius, int* worst) const {
  float deepest = 0;
  if (worst) *worst = -1;
  for (int v = 0; v < int(pos_.size()); ++v) {
    if (group_[v] < 0 || !probe[group_[v]]) continue;
    Hit h = closest(pos_[v], into, radius);
    if (h.found && -h.distance > deepest) {
      deepest = -h.distance;
      if (worst) *worst = v;
    }
  }
  return deepest;
}

} // namespace tactile::gen
