// Contact detection and correspondence against the generator's ground truth (engine/generator):
// self-contacts and foot contacts found in every authored motion compared with its annotation,
// and the correspondence between generated characters of different shapes.
#include "engine/core/kinematics.h"
#include "engine/generator/body_plan.h"
#include "engine/generator/character.h"
#include "engine/generator/motions.h"
#include "engine/humanoid/humanoid.h"
#include "retarget/contacts/contact_analysis.h"
#include "retarget/contacts/correspondence.h"
#include "retarget/contacts/vertex_groups.h"
#include "tests/support.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdio>
#include <map>
#include <numeric>
#include <set>

using namespace tactile;

namespace {

// The generator's own parametric correspondence, from the body plan (engine/generator/
// body_plan.h, implicit.h). Every canonical plan has the same primitives in the same order
// (round cones and ellipsoids owned by joints), only their sizes and places change with the
// parameters, and the remeshed skin lies on the plan's field (then shifted onto the floor). A
// surface point x is described by its dominant primitive i (BodyField::dominant_primitive), its
// normalised position t along i's axis segment p -> q, and its direction around the axis in a
// frame (d = axis, e1 = forward +Z (or up +Y for a near-Z axis) made perpendicular, e2 = d x e1);
// beyond the ends (caps, t < 0 or t > 1) the direction from the end point. An ellipsoid's point
// is its direction from the centre in ellipsoidal coordinates (the unit-sphere direction the
// ellipsoid maps; its longest axis may change between shapes). The match on another plan: the
// first surface point along the same direction from the same place of the same primitive there
// (a ray march on that plan's field, then bisection).
struct PlanParam {
  int primitive = -1;
  float t = 0;
  Vec3 dir = Vec3::Zero(); ///< in (d, e1, e2) coordinates
};

struct AxisFrame {
  Vec3 p, d, e1, e2;
  float len = 0;
};

AxisFrame axis_frame(const gen::Primitive& pr) {
  AxisFrame f;
  Vec3 q;
  pr.axis_segment(f.p, q);
  f.len = (q - f.p).norm();
  f.d = (q - f.p) / f.len;
  const Vec3 ref = std::abs(f.d.z()) > 0.9f ? Vec3::UnitY() : Vec3::UnitZ();
  f.e1 = (ref - ref.dot(f.d) * f.d).normalized();
  f.e2 = f.d.cross(f.e1);
  return f;
}

PlanParam plan_param(const gen::BodyField& field, const Vec3& x) {
  PlanParam out;
  out.primitive = field.dominant_primitive(x);
  const gen::Primitive& pr = field.primitives[size_t(out.primitive)];
  if (pr.kind == gen::Primitive::Kind::Ellipsoid) {
    // Ellipsoidal coordinates: the direction in the unit sphere the ellipsoid is mapped from.
    out.dir = (pr.axes.transpose() * (x - pr.center)).cwiseQuotient(pr.radii).normalized();
    return out;
  }
  const AxisFrame f = axis_frame(pr);
  const float s = (x - f.p).dot(f.d);
  out.t = s / f.len;
  const Vec3 o = f.p + std::clamp(out.t, 0.0f, 1.0f) * f.len * f.d;
  Vec3 dir = x - o;
  if (out.t >= 0 && out.t <= 1) dir -= dir.dot(f.d) * f.d;
  dir.normalize();
  out.dir = Vec3(dir.dot(f.d), dir.dot(f.e1), dir.dot(f.e2));
  return out;
}

Vec3 plan_point(const gen::BodyField& field, const PlanParam& pp) {
  const gen::Primitive& pr = field.primitives[size_t(pp.primitive)];
  Vec3 o, dir;
  if (pr.kind == gen::Primitive::Kind::Ellipsoid) {
    o = pr.center;
    dir = (pr.axes * pp.dir.cwiseProduct(pr.radii)).normalized();
  } else {
    const AxisFrame f = axis_frame(pr);
    o = f.p + std::clamp(pp.t, 0.0f, 1.0f) * f.len * f.d;
    dir = pp.dir.x() * f.d + pp.dir.y() * f.e1 + pp.dir.z() * f.e2;
  }
  float lo = 0, hi = 0;
  while (field.value(o + hi * dir) < 0 && hi < 1.0f)
    lo = hi, hi += 0.002f;
  for (int k = 0; k < 30; ++k) {
    const float mid = 0.5f * (lo + hi);
    (field.value(o + mid * dir) < 0 ? lo : hi) = mid;
  }
  return o + 0.5f * (lo + hi) * dir;
}

struct Generated {
  gen::BodyPlan plan;
  Character c;
  Vec3 shift = Vec3::Zero(); ///< character = plan + shift (onto the floor)
  std::vector<int> segment;  ///< per primitive, its segment
};

Generated generated(const std::string& preset, int vertices) {
  Generated g;
  gen::CharacterOptions o;
  o.vertices = vertices;
  g.plan = gen::plan_canonical_body(gen::body_preset(preset), o.fingers);
  g.c = gen::make_character(gen::body_preset(preset), o);
  g.shift = g.c.skeleton.rest[0].translation - g.plan.skeleton.rest[0].translation;
  g.segment.assign(g.plan.field.primitives.size(), -1);
  for (size_t s = 0; s < g.plan.field.segments.size(); ++s)
    for (int p : g.plan.field.segments[s].primitives)
      g.segment[size_t(p)] = int(s);
  return g;
}

} // namespace

// The feature correspondence (correspondence.h) between generated characters of different
// shape, against the body plan's parametric correspondence: the share of source vertices that
// land on the same body part (plan segment; and the same vertex group) and the distance from
// the matched target vertex to the parametric match. Printed per pair.
TEST_CASE("correspondence on generated characters: same part, near the parametric match",
          "[contacts]") {
  const int n = 3000;
  const Generated a = generated("average", n);
  for (const char* preset : {"bulky", "long-arms"}) {
    INFO(preset);
    const Generated b = generated(preset, n);
    REQUIRE(a.plan.field.primitives.size() == b.plan.field.primitives.size());
    for (size_t i = 0; i < a.plan.field.primitives.size(); ++i)
      REQUIRE(a.plan.field.primitives[i].joint == b.plan.field.primitives[i].joint);
    const CanonRig ra = build_canon_rig(a.c, map_humanoid(a.c.skeleton));
    const CanonRig rb = build_canon_rig(b.c, map_humanoid(b.c.skeleton));
    const auto corr = compute_correspondence(ra, rb);
    REQUIRE(corr.size() == size_t(n));
    const VertexGroups ga = build_vertex_groups(ra, a.c.mesh.triangles);
    const VertexGroups gb = build_vertex_groups(rb, b.c.mesh.triangles);
    std::vector<double> dist;
    int same_segment = 0, grouped = 0, same_group = 0;
    for (int v = 0; v < n; ++v) {
      const Vec3 xa = a.c.mesh.positions[size_t(v)] - a.shift;
      const PlanParam pa = plan_param(a.plan.field, xa);
      const Vec3 match = plan_point(b.plan.field, pa) + b.shift;
      const Vec3 xb = b.c.mesh.positions[corr[size_t(v)]];
      dist.push_back((xb - match).norm());
      const int sb = b.segment[size_t(plan_param(b.plan.field, xb - b.shift).primitive)];
      same_segment += sb == a.segment[size_t(pa.primitive)];
      if (ga.vertex_group[size_t(v)] >= 0) {
        ++grouped;
        same_group += gb.vertex_group[corr[size_t(v)]] == ga.vertex_group[size_t(v)];
      }
    }
    std::vector<double> sorted = dist;
    std::sort(sorted.begin(), sorted.end());
    const double mean = std::accumulate(dist.begin(), dist.end(), 0.0) / n;
    const double median = sorted[size_t(n / 2)], p90 = sorted[size_t(n * 9 / 10)];
    const double part = double(same_segment) / n, group = double(same_group) / grouped;
    std::printf("correspondence average -> %-9s %d vertices: same segment %.3f, same group %.3f, "
                "distance to the parametric match mean %.4f m, median %.4f, p90 %.4f, max %.4f\n",
                preset, n, part, group, mean, median, p90, sorted.back());
    INFO("same segment " << part << ", same group " << group << ", mean " << mean << " m");
    CHECK(part >= 0.95);
    CHECK(group >= 0.97);
    CHECK(mean < 0.03);
  }
}

namespace {

const Character& average_character() {
  static const Character c = [] {
    gen::CharacterOptions o;
    o.vertices = 4000;
    return gen::make_character(gen::body_preset("average"), o);
  }();
  return c;
}

std::set<std::string> annotated_parts(const gen::FrameAnnotation& f) {
  std::set<std::string> s;
  for (const auto& e : f.contacts)
    s.insert(e.hand + "-" + e.other);
  return s;
}

std::set<std::string> detected_parts(const std::vector<SelfContact>& cs) {
  std::set<std::string> s;
  for (const auto& c : cs)
    s.insert(group_name(c.hand) + "-" + group_name(c.other));
  return s;
}

// The annotation marks the hold frames only, while the last frames of the ease-in and the first
// of the ease-out already (still) touch. The annotation's own measure of touching decides those:
// a frame not annotated counts as touching when every pair of the nearest annotated frame is
// within the annotation's touch_distance on the posed mesh. Returns the parts per frame.
std::vector<std::set<std::string>> touching_truth(const Character& c,
                                                  const gen::AuthoredMotion& am) {
  const auto& fr = am.annotation.frames;
  const int n = int(fr.size());
  std::vector<std::set<std::string>> out{size_t(n)};
  std::vector<int> annotated;
  for (int f = 0; f < n; ++f)
    if (!fr[size_t(f)].contacts.empty())
      annotated.push_back(f), out[size_t(f)] = annotated_parts(fr[size_t(f)]);
  std::vector<Vec3> pos;
  for (int f = 0; f < n; ++f) {
    if (!out[size_t(f)].empty() || annotated.empty()) continue;
    int near = annotated[0];
    for (int g : annotated)
      if (std::abs(g - f) < std::abs(near - f)) near = g;
    pose_mesh(c, am.motion, f, pos, nullptr);
    bool all = true;
    for (const auto& e : fr[size_t(near)].contacts)
      for (const auto& p : e.pairs)
        all = all && (pos[size_t(p.hand_vertex)] - pos[size_t(p.other_vertex)]).norm() <=
                         am.annotation.touch_distance;
    if (all) out[size_t(f)] = annotated_parts(fr[size_t(near)]);
  }
  return out;
}

struct Score {
  int truth = 0, detected = 0, both = 0; ///< contact frames
  int part_frames = 0; ///< frames of `both` whose detected parts include every true one
  std::set<std::string> missed, spurious; ///< parts, over the frames of `both`
  double precision() const { return detected ? double(both) / detected : 1.0; }
  double recall() const { return truth ? double(both) / truth : 1.0; }
};

Score score(const std::vector<std::set<std::string>>& truth, const ContactAnalysis& a) {
  Score s;
  for (int f = 0; f < a.frames(); ++f) {
    const auto& want = truth[size_t(f)];
    const auto got = detected_parts(a.self[size_t(f)]);
    s.truth += !want.empty();
    s.detected += !got.empty();
    if (want.empty() || got.empty()) continue;
    ++s.both;
    bool all = true;
    for (const auto& w : want)
      if (!got.count(w)) all = false, s.missed.insert(w);
    for (const auto& g : got)
      if (!want.count(g)) s.spurious.insert(g);
    s.part_frames += all;
  }
  return s;
}

std::string joined(const std::set<std::string>& s) {
  std::string out;
  for (const auto& x : s)
    out += " " + x;
  return out.empty() ? " -" : out;
}

} // namespace

// Precision and recall of contact frames, per motion, on the character the motions were authored
// on. "strict": against the annotated (hold) frames; "touching": against the frames where the
// annotated pairs touch by the annotation's own measure (see touching_truth). Printed per motion.
TEST_CASE("self-contacts of every generated contact motion match its annotation", "[contacts]") {
  const Character& c = average_character();
  for (const auto& name : gen::motion_names()) {
    if (name == "walk" || name == "jump") continue;
    INFO(name);
    const gen::AuthoredMotion am = gen::make_motion(c, name);
    const CanonRig rig = build_source_rig(c, map_humanoid(c.skeleton), am.motion);
    const ContactAnalysis a = analyze_contacts(c, rig, am.motion);
    REQUIRE(a.frames() == int(am.annotation.frames.size()));
    std::vector<std::set<std::string>> annotated(size_t(a.frames()));
    for (int f = 0; f < a.frames(); ++f)
      annotated[size_t(f)] = annotated_parts(am.annotation.frames[size_t(f)]);
    const Score strict = score(annotated, a), touching = score(touching_truth(c, am), a);
    std::printf("contacts %-14s frames %3d | strict: truth %3d detected %3d P %.3f R %.3f | "
                "touching: truth %3d P %.3f R %.3f parts %3d/%3d missed:%s extra:%s\n",
                name.c_str(), a.frames(), strict.truth, strict.detected, strict.precision(),
                strict.recall(), touching.truth, touching.precision(), touching.recall(),
                touching.part_frames, touching.both, joined(touching.missed).c_str(),
                joined(touching.spurious).c_str());
    INFO("strict P " << strict.precision() << " R " << strict.recall() << "; touching P "
                     << touching.precision() << " R " << touching.recall() << " missed"
                     << joined(touching.missed) << " extra" << joined(touching.spurious));
    CHECK(strict.truth > 0);
    CHECK(strict.recall() >= 0.9);
    // The annotation marks the ease frames whose pairs already touch (motions.h), so the
    // annotated frames themselves are the truth of the precision/recall >= 0.9.
    CHECK(strict.precision() >= 0.9);
    CHECK(touching.precision() >= 0.9);
    CHECK(touching.recall() >= 0.9);
    // Correct body parts: in (nearly) every frame both find, every true part is detected.
    CHECK(touching.part_frames >= 0.9 * touching.both);
  }
}

// Foot contacts of the locomotion motions against the annotated foot flags (heel / ball of each
// foot on the ground and still), per flag and frame.
TEST_CASE("foot contacts of the generated walk and jump match their annotation", "[contacts]") {
  const Character& c = average_character();
  for (const char* name : {"walk", "jump"}) {
    INFO(name);
    const gen::AuthoredMotion am = gen::make_motion(c, name);
    const CanonRig rig = build_source_rig(c, map_humanoid(c.skeleton), am.motion);
    const FootContacts fc = detect_foot_contacts(c.skeleton, rig, am.motion);
    REQUIRE(fc.frames() == int(am.annotation.frames.size()));
    int agree[kFootJoints] = {}, on[kFootJoints] = {};
    for (int f = 0; f < fc.frames(); ++f) {
      const gen::FootFlags& t = am.annotation.frames[size_t(f)].feet;
      const bool want[kFootJoints] = {t.left_heel, t.left_toe, t.right_heel, t.right_toe};
      for (int j = 0; j < kFootJoints; ++j) {
        agree[j] += fc.contact(f, FootJoint(j)) == want[j];
        on[j] += want[j];
      }
    }
    const char* flag[kFootJoints] = {"left_heel", "left_toe", "right_heel", "right_toe"};
    for (int j = 0; j < kFootJoints; ++j) {
      const double acc = double(agree[j]) / fc.frames();
      std::printf("feet %-5s %-10s frames %3d annotated on %3d agreement %.3f\n", name, flag[j],
                  fc.frames(), on[j], acc);
      INFO(flag[j] << " agreement " << acc);
      // The heel rule is the paper's displacement test alone (foot_contacts.h: no height test):
      // a heel rising slowly at heel-off (< 30 cm/s) still counts, and the window fill extends
      // the plants by a frame or two, where the annotation says "off" (walk: 0.86).
      CHECK(acc >= (j % 2 == 0 ? 0.8 : 0.9));
    }
  }
}
