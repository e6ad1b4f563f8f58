#include "engine/generator/implicit.h"

#include "engine/core/error.h"

#include <algorithm>
#include <cmath>

namespace tactile::gen {

namespace {

constexpr float kFar = 1e6f;

float box_distance(const Vec3& lo, const Vec3& hi, const Vec3& qlo, const Vec3& qhi) {
  Vec3 gap = (lo - qhi).cwiseMax(qlo - hi).cwiseMax(Vec3::Zero());
  return gap.norm();
}

} // namespace

float smooth_min(float a, float b, float k) {
  if (k <= 0) return std::min(a, b);
  float h = std::max(k - std::abs(a - b), 0.0f) / k;
  return std::min(a, b) - h * h * k * 0.25f;
}

Primitive Primitive::round_cone(const Vec3& a, float ra, const Vec3& b, float rb, int joint) {
  Primitive p;
  p.kind = Kind::RoundCone;
  p.a = a;
  p.b = b;
  p.ra = ra;
  p.rb = rb;
  p.joint = joint;
  return p;
}

Primitive Primitive::ellipsoid(const Vec3& center, const Vec3& radii, int joint, const Mat3& axes) {
  Primitive p;
  p.kind = Kind::Ellipsoid;
  p.center = center;
  p.radii = radii;
  p.axes = axes;
  p.joint = joint;
  return p;
}

float Primitive::distance(const Vec3& p) const {
  if (kind == Kind::Ellipsoid) {
    // First-order distance F / |grad F| of F = |q / r| - 1 in the ellipsoid's frame.
    Vec3 q = axes.transpose() * (p - center);
    Vec3 s = q.cwiseQuotient(radii);
    float k0 = s.norm();
    float k1 = q.cwiseQuotient(radii.cwiseProduct(radii)).norm();
    if (k1 < 1e-12f) return -radii.minCoeff();
    return k0 * (k0 - 1.0f) / k1;
  }
  // Round cone: in the plane (t along the axis, r away from it) the solid is the convex hull of
  // the circles (0, ra) and (len, rb). The side touches both circles along the direction
  // d = (cos th, -sin th) with outward normal n = (sin th, cos th), sin th = (ra - rb) / len;
  // the tangent points sit at u = 0 and u = len cos th along d.
  Vec3 axis = b - a;
  float len = axis.norm();
  Vec3 pa = p - a;
  if (len < 1e-9f || std::abs(ra - rb) >= len) {
    float d0 = pa.norm() - ra, d1 = (p - b).norm() - rb;
    return std::min(d0, d1);
  }
  Vec3 u = axis / len;
  float t = pa.dot(u);
  float r = std::sqrt(std::max(pa.squaredNorm() - t * t, 0.0f));
  float sn = (ra - rb) / len;
  float cs = std::sqrt(std::max(1.0f - sn * sn, 0.0f));
  float along = t * cs - r * sn;
  if (along < 0) return std::sqrt(t * t + r * r) - ra;
  if (along > len * cs) return std::sqrt((t - len) * (t - len) + r * r) - rb;
  return t * sn + r * cs - ra;
}

void Primitive::bounds(Vec3& lo, Vec3& hi) const {
  if (kind == Kind::Ellipsoid) {
    // Half extent along world axis i: |row i of (axes * diag(radii))|.
    Mat3 m = axes * radii.asDiagonal();
    Vec3 ext(m.row(0).norm(), m.row(1).norm(), m.row(2).norm());
    lo = center - ext;
    hi = center + ext;
    return;
  }
  lo = (a - Vec3::Constant(ra)).cwiseMin(b - Vec3::Constant(rb));
  hi = (a + Vec3::Constant(ra)).cwiseMax(b + Vec3::Constant(rb));
}

float Primitive::thickness(const Vec3& p) const {
  if (kind == Kind::Ellipsoid) return radii.minCoeff();
  Vec3 ab = b - a;
  float l2 = ab.squaredNorm();
  float t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0f, 1.0f) : 0.0f;
  return ra + (rb - ra) * t;
}

void Primitive::axis_segment(Vec3& p, Vec3& q) const {
  if (kind == Kind::RoundCone) {
    p = a;
    q = b;
    return;
  }
  int k = 0;
  radii.maxCoeff(&k);
  Vec3 dir = axes.col(k) * radii[k];
  p = center - dir;
  q = center + dir;
}

void BodyField::finalize() {
  max_blend_ = ground_blend;
  children_.assign(segments.size(), {});
  for (size_t s = 0; s < segments.size(); ++s)
    if (segments[s].parent >= 0 && segments[s].parent < int(s))
      children_[segments[s].parent].push_back(int(s));
  for (size_t s = 0; s < segments.size(); ++s) {
    Segment& seg = segments[s];
    if (seg.parent >= int(s) || seg.parent < -1)
      throw Error("body field: segment " + seg.name + " has a bad parent");
    if (seg.primitives.empty()) throw Error("body field: segment " + seg.name + " is empty");
    seg.lo = Vec3::Constant(kFar);
    seg.hi = Vec3::Constant(-kFar);
    for (int i : seg.primitives) {
      if (i < 0 || i >= int(primitives.size()))
        throw Error("body field: segment " + seg.name + " has a bad primitive index");
      Vec3 lo, hi;
      primitives[i].bounds(lo, hi);
      seg.lo = seg.lo.cwiseMin(lo);
      seg.hi = seg.hi.cwiseMax(hi);
    }
    // Smooth unions bulge out by up to k / 4 beyond the primitives.
    const float bulge = 0.5f * std::max(seg.blend, seg.internal_blend) + ground_blend;
    seg.lo -= Vec3::Constant(bulge);
    seg.hi += Vec3::Constant(bulge);
    max_blend_ = std::max({max_blend_, seg.blend, seg.internal_blend});
  }
}

float BodyField::max_blend() const {
  return max_blend_;
}

void BodyField::relevant_segments(const Vec3& lo, const Vec3& hi, float margin,
                                  std::vector<int>& out) const {
  out.clear();
  for (int s = 0; s < int(segments.size()); ++s)
    if (box_distance(segments[s].lo, segments[s].hi, lo, hi) < margin) out.push_back(s);
}

float BodyField::value(const Vec3& p, const int* near, int count) const {
  // Segment fields (kFar for the segments not listed).
  const int ns = int(segments.size());
  float fs[128];
  std::vector<float> big;
  if (ns > 128) big.resize(2 * ns);
  float* f = ns > 128 ? big.data() : fs;
  for (int s = 0; s < ns; ++s)
    f[s] = kFar;
  for (int q = 0; q < count; ++q) {
    const Segment& seg = segments[near[q]];
    float v = kFar;
    bool first = true;
    for (int i : seg.primitives) {
      float d = primitives[i].distance(p);
      v = first ? d : smooth_min(v, d, seg.internal_blend);
      first = false;
    }
    if (seg.ground_cut) v = -smooth_min(-v, p.y() - floor_y, ground_blend);
    f[near[q]] = v;
  }
  // Fold the tree bottom-up: a segment with children is the union of its blends with each
  // child subtree, G_s = min_c smin(F_s, G_c, k_c); siblings never blend with each other.
  float gs[128];
  float* g = ns > 128 ? big.data() + ns : gs;
  for (int s = ns - 1; s >= 0; --s) {
    const auto& kids = children_[s];
    if (kids.empty()) {
      g[s] = f[s];
      continue;
    }
    float v = kFar;
    for (int c : kids)
      v = std::min(v, smooth_min(f[s], g[c], segments[c].blend));
    g[s] = v;
  }
  float result = kFar;
  for (int s = 0; s < ns; ++s)
    if (segments[s].parent < 0) result = std::min(result, g[s]);
  return result;
}

// Segments near a point, into a fixed buffer (falls back to a vector for huge bodies).
int BodyField::near_point(const Vec3& p, int* buf, int cap, std::vector<int>& spill) const {
  const float margin = max_blend_ + 0.05f;
  int n = 0;
  spill.clear();
  for (int s = 0; s < int(segments.size()); ++s)
    if (box_distance(segments[s].lo, segments[s].hi, p, p) < margin) {
      if (n < cap) {
        buf[n] = s;
      } else {
        if (n == cap) spill.assign(buf, buf + cap);
        spill.push_back(s);
      }
      ++n;
    }
  return n;
}

float BodyField::value(const Vec3& p) const {
  int buf[128];
  std::vector<int> spill;
  int n = near_point(p, buf, 128, spill);
  if (n == 0) {
    // Far from everything: distance to the nearest segment box is a fine positive value.
    float d = kFar;
    for (const auto& seg : segments)
      d = std::min(d, box_distance(seg.lo, seg.hi, p, p));
    return d;
  }
  return n <= 128 ? value(p, buf, n) : value(p, spill.data(), n);
}

Vec3 BodyField::gradient(const Vec3& p) const {
  const float e = 2e-4f;
  int buf[128];
  std::vector<int> spill;
  int n = near_point(p, buf, 128, spill);
  const int* near = n <= 128 ? buf : spill.data();
  auto v = [&](const Vec3& q) { return n == 0 ? value(q) : value(q, near, n); };
  return Vec3(v(p + Vec3(e, 0, 0)) - v(p - Vec3(e, 0, 0)),
              v(p + Vec3(0, e, 0)) - v(p - Vec3(0, e, 0)),
              v(p + Vec3(0, 0, e)) - v(p - Vec3(0, 0, e))) /
         (2 * e);
}

float BodyField::project(Vec3& p, float max_step) const {
  float f = value(p);
  for (int it = 0; it < 10 && std::abs(f) > 1e-6f; ++it) {
    Vec3 g = gradient(p);
    float g2 = g.squaredNorm();
    if (g2 < 1e-10f) break;
    Vec3 step = g * (f / g2);
    float len = step.norm();
    if (len > max_step) step *= max_step / len;
    Vec3 q = p - step;
    float fq = value(q);
    // Damping: halve the step while it does not reduce |f| (kinks between blended segments).
    for (int h = 0; h < 4 && std::abs(fq) > std::abs(f); ++h) {
      step *= 0.5f;
      q = p - step;
      fq = value(q);
    }
    if (std::abs(fq) >= std::abs(f)) break;
    p = q;
    f = fq;
  }
  return std::abs(f);
}

int BodyField::dominant_primitive(const Vec3& p) const {
  int best = 0;
  float bd = kFar;
  for (int i = 0; i < int(primitives.size()); ++i) {
    float d = primitives[i].distance(p);
    if (d < bd) {
      bd = d;
      best = i;
    }
  }
  return best;
}

float BodyField::local_thickness(const Vec3& p) const {
  return primitives[dominant_primitive(p)].thickness(p);
}

void BodyField::bounds(Vec3& lo, Vec3& hi) const {
  lo = Vec3::Constant(kFar);
  hi = Vec3::Constant(-kFar);
  for (const auto& s : segments) {
    lo = lo.cwiseMin(s.lo);
    hi = hi.cwiseMax(s.hi);
  }
}

} // namespace tactile::gen
