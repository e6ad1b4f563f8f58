#include "engine/core/model.h"

#include "engine/core/error.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace tactile {

Mat4 Transform::matrix() const {
  Mat4 m = Mat4::Identity();
  m.block<3, 3>(0, 0) = rotation.normalized().toRotationMatrix() * scale.asDiagonal();
  m.block<3, 1>(0, 3) = translation;
  return m;
}

Transform Transform::from_matrix(const Mat4& m) {
  Transform t;
  t.translation = m.block<3, 1>(0, 3);
  Mat3 a = m.block<3, 3>(0, 0);
  Vec3 s(a.col(0).norm(), a.col(1).norm(), a.col(2).norm());
  if (a.determinant() < 0) s.x() = -s.x();
  Mat3 r = a;
  for (int i = 0; i < 3; ++i)
    r.col(i) /= (s[i] != 0 ? s[i] : 1.0f);
  // Orthonormalise (removes round-off and any small shear) with an SVD.
  Eigen::JacobiSVD<Mat3> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 rr = svd.matrixU() * svd.matrixV().transpose();
  if (rr.determinant() < 0) {
    Mat3 u = svd.matrixU();
    u.col(2) = -u.col(2);
    rr = u * svd.matrixV().transpose();
  }
  t.rotation = Quat(rr).normalized();
  t.scale = s;
  return t;
}

int Skeleton::find(std::string_view name) const {
  for (int i = 0; i < size(); ++i)
    if (names[i] == name) return i;
  return -1;
}

std::vector<int> Skeleton::children(int j) const {
  std::vector<int> c;
  for (int i = j + 1; i < size(); ++i)
    if (parents[i] == j) c.push_back(i);
  return c;
}

std::vector<Mat4> Skeleton::rest_world() const {
  std::vector<Mat4> w(size());
  for (int i = 0; i < size(); ++i) {
    Mat4 l = rest[i].matrix();
    w[i] = parents[i] < 0 ? l : Mat4(w[parents[i]] * l);
  }
  return w;
}

void Skeleton::validate() const {
  if (names.empty()) throw Error("skeleton has no joints");
  if (parents.size() != names.size() || rest.size() != names.size())
    throw Error("skeleton arrays disagree in size");
  for (int i = 0; i < size(); ++i) {
    if (parents[i] >= i || parents[i] < -1)
      throw Error("skeleton joint " + names[i] + " is not in topological order");
    const Transform& t = rest[i];
    if (!t.translation.allFinite() || !t.rotation.coeffs().allFinite() || !t.scale.allFinite())
      throw Error("skeleton joint " + names[i] + " has a non-finite rest transform");
  }
}

void Mesh::compute_normals() {
  normals.assign(positions.size(), Vec3::Zero());
  for (const auto& t : triangles) {
    const Vec3& a = positions[t[0]];
    const Vec3& b = positions[t[1]];
    const Vec3& c = positions[t[2]];
    Vec3 n = (b - a).cross(c - a); // length = 2 * area: area weighting
    for (int k = 0; k < 3; ++k)
      normals[t[k]] += n;
  }
  for (auto& n : normals) {
    float l = n.norm();
    n = l > 0 ? Vec3(n / l) : Vec3(0, 1, 0);
  }
}

void Mesh::bounds(Vec3& mn, Vec3& mx) const {
  mn = Vec3::Constant(std::numeric_limits<float>::max());
  mx = Vec3::Constant(-std::numeric_limits<float>::max());
  for (const auto& p : positions) {
    mn = mn.cwiseMin(p);
    mx = mx.cwiseMax(p);
  }
}

void Skin::normalize() {
  for (size_t v = 0; v < weights.size(); ++v) {
    auto& w = weights[v];
    auto& j = joints[v];
    std::array<int, kMaxInfluences> order;
    std::iota(order.begin(), order.end(), 0);
    for (float x : w)
      if (!std::isfinite(x) || x < 0)
        throw Error("vertex " + std::to_string(v) + " has a non-finite or negative skin weight");
    std::sort(order.begin(), order.end(), [&](int a, int b) { return w[a] > w[b]; });
    std::array<int, kMaxInfluences> nj{};
    std::array<float, kMaxInfluences> nw{};
    float sum = 0;
    for (int k = 0; k < kMaxInfluences; ++k) {
      nj[k] = w[order[k]] > 1e-6f ? j[order[k]] : 0;
      nw[k] = w[order[k]] > 1e-6f ? w[order[k]] : 0.0f;
      sum += nw[k];
    }
    if (!(sum > 0)) throw Error("vertex " + std::to_string(v) + " has all skin weights zero");
    for (auto& x : nw)
      x /= sum;
    w = nw;
    j = nj;
  }
}

Motion Motion::rest_pose(const Skeleton& s, int frames, float fps) {
  Motion m;
  m.fps = fps;
  m.frames = frames;
  m.joints = s.size();
  m.rotations.resize(size_t(frames) * m.joints);
  m.translations.resize(size_t(frames) * m.joints);
  bool scaled = false;
  for (const auto& t : s.rest)
    scaled |= !t.scale.isApprox(Vec3::Ones(), 1e-6f);
  if (scaled) m.scales.resize(size_t(frames) * m.joints);
  for (int f = 0; f < frames; ++f)
    for (int j = 0; j < m.joints; ++j) {
      m.rotation(f, j) = s.rest[j].rotation;
      m.translation(f, j) = s.rest[j].translation;
      if (scaled) m.scales[size_t(f) * m.joints + j] = s.rest[j].scale;
    }
  return m;
}

Transform Motion::local(int f, int j) const {
  Transform t;
  t.rotation = rotation(f, j);
  t.translation = translation(f, j);
  t.scale = scale(f, j);
  return t;
}

void Motion::validate(const Skeleton& s) const {
  if (joints != s.size())
    throw Error("motion '" + name + "' has " + std::to_string(joints) + " joints, skeleton has " +
                std::to_string(s.size()));
  if (frames <= 0) throw Error("motion '" + name + "' has no frames");
  if (!(fps > 0) || !std::isfinite(fps)) throw Error("motion '" + name + "' has an invalid fps");
  size_t n = size_t(frames) * joints;
  if (rotations.size() != n || translations.size() != n || (!scales.empty() && scales.size() != n))
    throw Error("motion '" + name + "' arrays disagree in size");
  for (size_t i = 0; i < n; ++i) {
    if (!rotations[i].coeffs().allFinite() || !translations[i].allFinite() ||
        (!scales.empty() && !scales[i].allFinite()))
      throw Error("motion '" + name + "' has a non-finite value at frame " +
                  std::to_string(i / joints) + ", joint " + s.names[i % joints]);
    if (std::abs(rotations[i].squaredNorm() - 1.0f) > 1e-3f)
      throw Error("motion '" + name + "' has a non-unit quaternion at frame " +
                  std::to_string(i / joints));
  }
}

Motion resample(const Motion& m, float fps) {
  if (!(fps > 0)) throw Error("resample: fps must be positive");
  if (m.frames <= 1 || std::abs(fps - m.fps) < 1e-6f) {
    Motion r = m;
    r.fps = fps;
    return r;
  }
  float dur = m.duration();
  int frames = std::max(1, int(std::lround(dur * fps)) + 1);
  Motion r;
  r.name = m.name;
  r.fps = fps;
  r.frames = frames;
  r.joints = m.joints;
  r.rotations.resize(size_t(frames) * m.joints);
  r.translations.resize(size_t(frames) * m.joints);
  if (!m.scales.empty()) r.scales.resize(size_t(frames) * m.joints);
  for (int f = 0; f < frames; ++f) {
    float src = frames > 1 ? float(f) * (m.frames - 1) / float(frames - 1) : 0.0f;
    int a = std::min(int(std::floor(src)), m.frames - 1);
    int b = std::min(a + 1, m.frames - 1);
    float u = src - a;
    for (int j = 0; j < m.joints; ++j) {
      r.rotation(f, j) = m.rotation(a, j).slerp(u, m.rotation(b, j)).normalized();
      r.translation(f, j) = (1 - u) * m.translation(a, j) + u * m.translation(b, j);
      if (!m.scales.empty())
        r.scales[size_t(f) * m.joints + j] = (1 - u) * m.scale(a, j) + u * m.scale(b, j);
    }
  }
  return r;
}

void Character::require_usable_mesh() const {
  if (!has_mesh()) return;
  if (mesh.triangles.empty()) throw Error(source_path, "the mesh has vertices but no triangles");
  Vec3 lo, hi;
  mesh.bounds(lo, hi);
  const float extent = (hi - lo).maxCoeff();
  if (!(hi.y() - lo.y() > 1e-6f * std::max(extent, 1.0f)))
    throw Error(source_path, "the mesh has no height (every vertex at one level)");
  const float tiny = 1e-12f * extent * extent;
  for (const auto& t : mesh.triangles) {
    const Vec3 e1 = mesh.positions[t[1]] - mesh.positions[t[0]];
    const Vec3 e2 = mesh.positions[t[2]] - mesh.positions[t[0]];
    if (e1.cross(e2).norm() > tiny) return;
  }
  throw Error(source_path, "every one of the mesh's " + std::to_string(mesh.triangles.size()) +
                               " triangles has zero area");
}

float Character::height() const {
  if (has_mesh()) {
    Vec3 mn, mx;
    mesh.bounds(mn, mx);
    return mx.y() - mn.y();
  }
  auto w = skeleton.rest_world();
  float lo = std::numeric_limits<float>::max(), hi = -lo;
  for (const auto& m : w) {
    lo = std::min(lo, m(1, 3));
    hi = std::max(hi, m(1, 3));
  }
  return w.empty() ? 0.0f : (hi - lo) * 1.1f;
}

Character scaled_character(const Character& c, float k) {
  Character out = c;
  for (Vec3& p : out.mesh.positions)
    p *= k;
  for (Transform& t : out.skeleton.rest)
    t.translation *= k;
  // world'_j = S(k) world_j S(1/k) (all translations scaled), so IB' = S(k) IB S(1/k): the
  // rotation-scale block is kept and the translation column scales by k.
  for (Mat4& ib : out.skin.inverse_bind)
    ib.block<3, 1>(0, 3) *= k;
  return out;
}

} // namespace tactile
