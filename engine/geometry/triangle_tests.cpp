// Exact triangle-triangle intersection and distance (declared in collision.h).
//
// Intersection: two closed triangles meet iff an edge of one meets the other triangle (their
// intersection is a convex set whose extreme points lie on an edge of one of them). Each
// segment-triangle test uses filtered orientation predicates in double precision: a sign is
// taken only when it exceeds the evaluation's rounding error bound (then it is exact), else it
// counts as zero. A segment with both ends in the plane (within rounding: exactly coplanar
// float points that double arithmetic cannot resolve, e.g. the planar quad columns of a
// cylinder) is decided by a 2D test in the plane; a crossing whose edge tests cannot be decided
// by the distance from the plane point to the triangle. Degenerate (zero-area) triangles are
// treated as their longest edge.
#include "engine/geometry/triangle_tests.h"
#include "engine/geometry/collision.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tactile::tritest {

namespace {

// Sign of (b - a) x (c - a) . (d - a) (> 0: d on the side the normal of abc points to), or 0
// when the double evaluation cannot decide it. The determinant is evaluated as
// (a - d) . ((b - d) x (c - d)) (the same value, negated), whose rounding error is bounded by
// 7.8e-16 times its permanent (Shewchuk's orient3d error bound A, which includes the rounding
// of the differences): beyond the bound the sign is exact. Float points that lie exactly in one
// plane but do not share an axis-aligned one (a planar quad column of a cylinder) evaluate to
// rounding noise of either sign, which a plain sign test takes for a crossing.
int orient3d(const D3& a, const D3& b, const D3& c, const D3& d) {
  const D3 ad = a - d, bd = b - d, cd = c - d;
  const double bc_x = bd.y() * cd.z() - bd.z() * cd.y();
  const double bc_y = bd.z() * cd.x() - bd.x() * cd.z();
  const double bc_z = bd.x() * cd.y() - bd.y() * cd.x();
  const double det = ad.x() * bc_x + ad.y() * bc_y + ad.z() * bc_z;
  const double perm = std::abs(ad.x()) * (std::abs(bd.y() * cd.z()) + std::abs(bd.z() * cd.y())) +
                      std::abs(ad.y()) * (std::abs(bd.z() * cd.x()) + std::abs(bd.x() * cd.z())) +
                      std::abs(ad.z()) * (std::abs(bd.x() * cd.y()) + std::abs(bd.y() * cd.x()));
  constexpr double kBound = 7.771561172376103e-16; // (7 + 56 eps) eps, eps = 2^-53
  if (det > kBound * perm) return -1;
  if (-det > kBound * perm) return 1;
  return 0;
}

double orient2d(const D2& a, const D2& b, const D2& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

bool on_segment_2d(const D2& a, const D2& b, const D2& p) {
  return std::min(a.x(), b.x()) <= p.x() && p.x() <= std::max(a.x(), b.x()) &&
         std::min(a.y(), b.y()) <= p.y() && p.y() <= std::max(a.y(), b.y());
}

// Closed segments ab and cd in 2D.
bool segments_intersect_2d(const D2& a, const D2& b, const D2& c, const D2& d) {
  double o1 = orient2d(a, b, c), o2 = orient2d(a, b, d);
  double o3 = orient2d(c, d, a), o4 = orient2d(c, d, b);
  if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0)))
    return true;
  if (o1 == 0 && on_segment_2d(a, b, c)) return true;
  if (o2 == 0 && on_segment_2d(a, b, d)) return true;
  if (o3 == 0 && on_segment_2d(c, d, a)) return true;
  if (o4 == 0 && on_segment_2d(c, d, b)) return true;
  return false;
}

bool point_in_triangle_2d(const D2& p, const D2& a, const D2& b, const D2& c) {
  double o0 = orient2d(a, b, p), o1 = orient2d(b, c, p), o2 = orient2d(c, a, p);
  return (o0 >= 0 && o1 >= 0 && o2 >= 0) || (o0 <= 0 && o1 <= 0 && o2 <= 0);
}

int dominant_axis(const D3& n) {
  D3 a = n.cwiseAbs();
  return a.x() >= a.y() ? (a.x() >= a.z() ? 0 : 2) : (a.y() >= a.z() ? 1 : 2);
}

D2 drop(const D3& v, int axis) {
  switch (axis) {
  case 0:
    return {v.y(), v.z()};
  case 1:
    return {v.z(), v.x()};
  default:
    return {v.x(), v.y()};
  }
}

// Segment pq against a non-degenerate triangle, both in the triangle's plane.
bool coplanar_segment_triangle(const D3& p, const D3& q, const Tri& t, int axis) {
  D2 a = drop(t.v[0], axis), b = drop(t.v[1], axis), c = drop(t.v[2], axis);
  D2 p2 = drop(p, axis), q2 = drop(q, axis);
  if (point_in_triangle_2d(p2, a, b, c) || point_in_triangle_2d(q2, a, b, c)) return true;
  return segments_intersect_2d(p2, q2, a, b) || segments_intersect_2d(p2, q2, b, c) ||
         segments_intersect_2d(p2, q2, c, a);
}

} // namespace

Tri make_tri(const D3& a, const D3& b, const D3& c) {
  Tri t;
  t.v[0] = a;
  t.v[1] = b;
  t.v[2] = c;
  t.n = (b - a).cross(c - a);
  double e = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
  t.degenerate = !(t.n.squaredNorm() > 1e-24 * e * e);
  if (t.degenerate) {
    // The longest edge stands for the triangle.
    double l0 = (b - a).squaredNorm(), l1 = (c - b).squaredNorm(), l2 = (a - c).squaredNorm();
    if (l0 >= l1 && l0 >= l2)
      t.s0 = a, t.s1 = b;
    else if (l1 >= l2)
      t.s0 = b, t.s1 = c;
    else
      t.s0 = c, t.s1 = a;
  }
  return t;
}

namespace {

// segment_triangle for a non-degenerate t, given the plane signs sp, sq of p and q against t.
bool segment_triangle_signed(const D3& p, const D3& q, int sp, int sq, const Tri& t, D3* hit);

} // namespace

bool segment_triangle(const D3& p, const D3& q, const Tri& t, D3* hit) {
  if (t.degenerate) {
    D3 c1, c2;
    double d2 = segment_segment(p, q, t.s0, t.s1, c1, c2);
    double scale = std::max({(q - p).squaredNorm(), (t.s1 - t.s0).squaredNorm(), 1e-300});
    if (d2 <= 1e-24 * scale) {
      if (hit) *hit = c1;
      return true;
    }
    return false;
  }
  return segment_triangle_signed(p, q, orient3d(t.v[0], t.v[1], t.v[2], p),
                                 orient3d(t.v[0], t.v[1], t.v[2], q), t, hit);
}

namespace {

bool segment_triangle_signed(const D3& p, const D3& q, int sp, int sq, const Tri& t, D3* hit) {
  if (sp * sq > 0) return false;
  if (sp == 0 && sq == 0) {
    // In the plane (within rounding): decided in 2D.
    bool r = coplanar_segment_triangle(p, q, t, dominant_axis(t.n));
    if (r && hit) {
      D3 c1, c2;
      segment_triangle_closest(p, q, t, c1, c2);
      *hit = c1;
    }
    return r;
  }
  // The plane point of the segment (an end point when it only touches the plane).
  const D3 n = t.n.normalized();
  const double dp = n.dot(p - t.v[0]), dq = n.dot(q - t.v[0]);
  const D3 x = sp == 0 ? p : sq == 0 ? q : D3(p + (q - p) * (dp / (dp - dq)));
  const int o0 = orient3d(p, q, t.v[0], t.v[1]);
  const int o1 = orient3d(p, q, t.v[1], t.v[2]);
  const int o2 = orient3d(p, q, t.v[2], t.v[0]);
  if (o0 != 0 && o1 != 0 && o2 != 0) {
    const bool r = (o0 > 0 && o1 > 0 && o2 > 0) || (o0 < 0 && o1 < 0 && o2 < 0);
    if (r && hit) *hit = x;
    return r;
  }
  // The line passes within rounding of an edge of t (or the segment is nearly in the plane):
  // the sign tests cannot decide, the distance from the plane point to t does (closed triangle,
  // touching within 1e-12 of the sizes involved counts).
  D3 on_t;
  const double size2 = std::max(
      {(q - p).squaredNorm(), (t.v[1] - t.v[0]).squaredNorm(), (t.v[2] - t.v[0]).squaredNorm()});
  const bool r = point_triangle(x, t, on_t) <= 1e-24 * size2;
  if (r && hit) *hit = x;
  return r;
}

} // namespace

bool intersect(const Tri& a, const Tri& b, D3* hit) {
  // Plane signs of each triangle's vertices against the other's plane (computed once: the edge
  // tests below reuse them), then the plane rejection (Moller): all vertices of one certainly
  // on one side of the other's plane.
  int sa[3] = {0, 0, 0}, sb[3] = {0, 0, 0}; // a's vertices vs b's plane, b's vs a's
  auto signs = [](const Tri& t, const Tri& o, int* out) {
    for (int k = 0; k < 3; ++k)
      out[k] = orient3d(t.v[0], t.v[1], t.v[2], o.v[k]);
    return out[0] != 0 && out[0] == out[1] && out[1] == out[2];
  };
  if (!b.degenerate && signs(b, a, sa)) return false;
  if (!a.degenerate && signs(a, b, sb)) return false;
  if (a.degenerate && b.degenerate) {
    D3 c1, c2;
    double d2 = segment_segment(a.s0, a.s1, b.s0, b.s1, c1, c2);
    double scale = std::max({(a.s1 - a.s0).squaredNorm(), (b.s1 - b.s0).squaredNorm(), 1e-300});
    if (d2 <= 1e-24 * scale) {
      if (hit) *hit = c1;
      return true;
    }
    return false;
  }
  if (a.degenerate) return segment_triangle(a.s0, a.s1, b, hit);
  if (b.degenerate) return segment_triangle(b.s0, b.s1, a, hit);
  for (int k = 0; k < 3; ++k)
    if (segment_triangle_signed(a.v[k], a.v[(k + 1) % 3], sa[k], sa[(k + 1) % 3], b, hit))
      return true;
  for (int k = 0; k < 3; ++k)
    if (segment_triangle_signed(b.v[k], b.v[(k + 1) % 3], sb[k], sb[(k + 1) % 3], a, hit))
      return true;
  return false;
}

// Ericson, Real-Time Collision Detection 5.1.9 (closest points of two segments), squared dist.
double segment_segment(const D3& p1, const D3& q1, const D3& p2, const D3& q2, D3& c1, D3& c2) {
  D3 d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0, t = 0;
  const double eps = 1e-300;
  if (a <= eps && e <= eps) {
    c1 = p1;
    c2 = p2;
    return (c1 - c2).squaredNorm();
  }
  if (a <= eps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    double c = d1.dot(r);
    if (e <= eps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 1e-14 * a * e ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  c1 = p1 + d1 * s;
  c2 = p2 + d2 * t;
  return (c1 - c2).squaredNorm();
}

// Ericson 5.1.5 (closest point on a triangle to a point); the triangle is non-degenerate.
D3 closest_on_triangle(const D3& p, const D3& a, const D3& b, const D3& c) {
  D3 ab = b - a, ac = c - a, ap = p - a;
  double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  D3 bp = p - b;
  double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  D3 cp = p - c;
  double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

double point_triangle(const D3& p, const Tri& t, D3& on_t) {
  if (t.degenerate) {
    D3 c1;
    return segment_segment(p, p, t.s0, t.s1, c1, on_t);
  }
  on_t = closest_on_triangle(p, t.v[0], t.v[1], t.v[2]);
  return (p - on_t).squaredNorm();
}

double segment_triangle_closest(const D3& p, const D3& q, const Tri& t, D3& on_seg, D3& on_t) {
  double best = std::numeric_limits<double>::infinity();
  D3 c1, c2;
  auto take = [&](double d2) {
    if (d2 < best) best = d2, on_seg = c1, on_t = c2;
  };
  if (t.degenerate) {
    take(segment_segment(p, q, t.s0, t.s1, c1, c2));
    return best;
  }
  for (int k = 0; k < 3; ++k)
    take(segment_segment(p, q, t.v[k], t.v[(k + 1) % 3], c1, c2));
  c1 = p;
  take(point_triangle(p, t, c2));
  c1 = q;
  take(point_triangle(q, t, c2));
  return best;
}

double distance(const Tri& a, const Tri& b, D3& on_a, D3& on_b) {
  D3 hit;
  if (intersect(a, b, &hit)) {
    on_a = on_b = hit;
    return 0.0;
  }
  double best = std::numeric_limits<double>::infinity();
  D3 c1, c2;
  auto take = [&](double d2, const D3& x, const D3& y) {
    if (d2 < best) best = d2, on_a = x, on_b = y;
  };
  auto edges = [](const Tri& t, int k, D3& p, D3& q) {
    if (t.degenerate) {
      p = t.s0, q = t.s1;
      return k == 0;
    }
    p = t.v[k], q = t.v[(k + 1) % 3];
    return true;
  };
  for (int i = 0; i < 3; ++i) {
    D3 p, q;
    if (!edges(a, i, p, q)) continue;
    for (int j = 0; j < 3; ++j) {
      D3 r, s;
      if (!edges(b, j, r, s)) continue;
      double d2 = segment_segment(p, q, r, s, c1, c2);
      take(d2, c1, c2);
    }
  }
  for (int k = 0; k < 3; ++k) {
    double d2 = point_triangle(a.v[k], b, c2);
    take(d2, a.v[k], c2);
    d2 = point_triangle(b.v[k], a, c1);
    take(d2, c1, b.v[k]);
  }
  return std::sqrt(best);
}

} // namespace tactile::tritest

namespace tactile {

bool triangles_intersect(const Vec3& a0, const Vec3& a1, const Vec3& a2, const Vec3& b0,
                         const Vec3& b1, const Vec3& b2) {
  using tritest::make_tri;
  return tritest::intersect(make_tri(a0.cast<double>(), a1.cast<double>(), a2.cast<double>()),
                            make_tri(b0.cast<double>(), b1.cast<double>(), b2.cast<double>()),
                            nullptr);
}

float triangle_distance(const Vec3& a0, const Vec3& a1, const Vec3& a2, const Vec3& b0,
                        const Vec3& b1, const Vec3& b2, Vec3* on_a, Vec3* on_b) {
  using tritest::make_tri;
  tritest::D3 pa, pb;
  double d =
      tritest::distance(make_tri(a0.cast<double>(), a1.cast<double>(), a2.cast<double>()),
                        make_tri(b0.cast<double>(), b1.cast<double>(), b2.cast<double>()), pa, pb);
  if (on_a) *on_a = pa.cast<float>();
  if (on_b) *on_b = pb.cast<float>();
  return float(d);
}

} // namespace tactile
