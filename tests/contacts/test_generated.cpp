// Contact detection and correspondence against the generator's ground truth (engine/generator):
// self-contacts and foot contacts found in every authored motion compared with its annotation,
// and the correspondence between generated characters of different shapes.
#include "engine/core/kinematics.h"
#include "engine/generator/character.h"
#include "engine/generator/motions.h"
#include "engine/humanoid/humanoid.h"
#include "retarget/contacts/contact_analysis.h"
#include "retarget/contacts/correspondence.h"
#include "retarget/contacts/vertex_groups.h"
#include "tests/support.h"

#include <catch2/catch.hpp>

#include <cstdio>
#include <map>
#include <set>

using namespace tactile;

namespace {

// The generator lays every body out on the same canonical skeleton (T-pose, facing +Z), so a
// bone-parametric correspondence is well defined: a vertex is described by its dominant
// canonical joint c, its position t along the bone c -> chain child (in bone lengths) and the
// direction of its offset around the bone (for bones without a child: the direction from the
// joint). The reference match of a source vertex is the target vertex of the same dominant joint
// with the closest (t, direction). This is independent of the feature the correspondence uses
// (absolute offsets divided by the height): bone lengths and girths differ between the shapes.
int chain_child(int c) {
  if (c == ci(Canon::Hips)) return ci(Canon::Spine);
  if (c == ci(Canon::Spine2)) return ci(Canon::Neck);
  for (int k = 0; k < kCanonCount; ++k)
    if (kCanonParent[k] == c) return k;
  return -1;
}

struct BoneParam {
  int joint = 0;
  float t = 0;
  Vec3 dir = Vec3::Zero();
};

std::vector<BoneParam> bone_params(const CanonRig& r) {
  const auto w = canonical_weights(r);
  const auto pos = aligned_rest_positions(r);
  std::vector<BoneParam> out(pos.size());
  for (size_t v = 0; v < pos.size(); ++v) {
    int g = 0;
    for (int c = 1; c < kCanonCount; ++c)
      if (w[v][c] > w[v][g]) g = c;
    const Vec3 x = pos[v] - r.rest_pos[g];
    BoneParam p;
    p.joint = g;
    const int ch = chain_child(g);
    if (ch >= 0) {
      Vec3 d = r.rest_pos[ch] - r.rest_pos[g];
      const float len = d.norm();
      d /= len;
      p.t = x.dot(d) / len;
      p.dir = (x - x.dot(d) * d).normalized();
    } else {
      p.dir = x.normalized();
    }
    out[v] = p;
  }
  return out;
}

} // namespace

TEST_CASE("correspondence on generated characters: same part, near the bone-parametric match",
          "[contacts]") {
  gen::CharacterOptions o;
  o.vertices = 3000;
  const Character a = gen::make_character(gen::body_preset("average"), o);
  for (const char* preset : {"bulky", "long-arms"}) {
    INFO(preset);
    const Character b = gen::make_character(gen::body_preset(preset), o);
    const CanonRig ra = build_canon_rig(a, map_humanoid(a.skeleton));
    const CanonRig rb = build_canon_rig(b, map_humanoid(b.skeleton));
    const auto corr = compute_correspondence(ra, rb);
    const auto pa = bone_params(ra), pb = bone_params(rb);
    const VertexGroups ga = build_vertex_groups(ra, a.mesh.triangles);
    const VertexGroups gb = build_vertex_groups(rb, b.mesh.triangles);
    double sum = 0;
    int same_part = 0, grouped = 0, same_group = 0;
    for (size_t i = 0; i < corr.size(); ++i) {
      int best = -1;
      double bd = 1e30;
      for (size_t j = 0; j < pb.size(); ++j) {
        if (pb[j].joint != pa[i].joint) continue;
        const double d =
            4.0 * (pa[i].t - pb[j].t) * (pa[i].t - pb[j].t) + (pa[i].dir - pb[j].dir).squaredNorm();
        if (d < bd) {
          bd = d;
          best = int(j);
        }
      }
      REQUIRE(best >= 0);
      sum += (b.mesh.positions[corr[i]] - b.mesh.positions[best]).norm();
      same_part += pb[corr[i]].joint == pa[i].joint;
      if (ga.vertex_group[i] >= 0) {
        ++grouped;
        same_group += gb.vertex_group[corr[i]] == ga.vertex_group[i];
      }
    }
    const double mean = sum / corr.size();
    const double part = double(same_part) / corr.size();
    const double group = double(same_group) / grouped;
    INFO("mean " << mean << " m, same dominant joint " << part << ", same group " << group);
    CHECK(part >= 0.98);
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
