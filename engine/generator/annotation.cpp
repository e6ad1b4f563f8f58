#include "engine/generator/annotation.h"

#include "engine/core/error.h"
#include "engine/core/kinematics.h"
#include "engine/generator/body_query.h"
#include "engine/generator/rig.h"

#include <algorithm>
#include <cmath>

namespace tactile::gen {

using nlohmann::json;

json MotionAnnotation::to_json() const {
  json per = json::array();
  for (size_t f = 0; f < frames.size(); ++f) {
    const auto& fr = frames[f];
    json contacts = json::array();
    for (const auto& c : fr.contacts) {
      json pairs = json::array();
      for (const auto& p : c.pairs)
        pairs.push_back({p.hand_vertex, p.other_vertex, p.distance});
      contacts.push_back({{"hand", c.hand}, {"other", c.other}, {"pairs", pairs}});
    }
    per.push_back({{"frame", int(f)},
                   {"contacts", contacts},
                   {"feet",
                    {{"left_heel", fr.feet.left_heel},
                     {"left_toe", fr.feet.left_toe},
                     {"right_heel", fr.feet.right_heel},
                     {"right_toe", fr.feet.right_toe}}}});
  }
  return {{"format", "tactile-contact-annotation"},
          {"version", 1},
          {"character", character},
          {"vertices", vertices},
          {"motion", motion},
          {"fps", fps},
          {"frames", int(frames.size())},
          {"touch_distance", touch_distance},
          {"per_frame", per}};
}

MotionAnnotation MotionAnnotation::from_json(const json& j, const std::string& file) {
  try {
    if (j.value("format", std::string()) != "tactile-contact-annotation")
      throw Error(file, "not a tactile contact annotation (missing \"format\")");
    MotionAnnotation a;
    a.character = j.at("character").get<std::string>();
    a.vertices = j.at("vertices").get<int>();
    a.motion = j.at("motion").get<std::string>();
    a.fps = j.at("fps").get<float>();
    a.touch_distance = j.value("touch_distance", 0.005f);
    const int n = j.at("frames").get<int>();
    const auto& per = j.at("per_frame");
    if (!per.is_array() || int(per.size()) != n)
      throw Error(file, "per_frame has " + std::to_string(per.size()) + " entries, expected " +
                            std::to_string(n));
    for (const auto& fr : per) {
      FrameAnnotation f;
      for (const auto& c : fr.at("contacts")) {
        ContactEntry e;
        e.hand = c.at("hand").get<std::string>();
        e.other = c.at("other").get<std::string>();
        for (const auto& p : c.at("pairs"))
          e.pairs.push_back({p.at(0).get<int>(), p.at(1).get<int>(), p.at(2).get<float>()});
        f.contacts.push_back(std::move(e));
      }
      const auto& ft = fr.at("feet");
      f.feet.left_heel = ft.at("left_heel").get<bool>();
      f.feet.left_toe = ft.at("left_toe").get<bool>();
      f.feet.right_heel = ft.at("right_heel").get<bool>();
      f.feet.right_toe = ft.at("right_toe").get<bool>();
      a.frames.push_back(std::move(f));
    }
    return a;
  } catch (const json::exception& e) {
    throw Error(file, std::string("malformed contact annotation: ") + e.what());
  }
}

int MotionAnnotation::contact_frames() const {
  int n = 0;
  for (const auto& f : frames)
    n += !f.contacts.empty();
  return n;
}

AnnotationCheck check_annotation(const Character& c, const Motion& m, const MotionAnnotation& a,
                                 float depth_radius) {
  AnnotationCheck r;
  if (int(a.frames.size()) != m.frames) {
    r.problem = "annotation has " + std::to_string(a.frames.size()) + " frames, motion has " +
                std::to_string(m.frames);
    return r;
  }
  if (a.vertices != c.mesh.vertex_count()) {
    r.problem = "annotation is for a mesh of " + std::to_string(a.vertices) +
                " vertices, the character has " + std::to_string(c.mesh.vertex_count());
    return r;
  }
  Rig rig(c);
  BodyQuery q(c);
  const Skeleton& s = c.skeleton;
  // Per hand: the probe (hand group) and the parts it may sink into (all but the hand, its
  // forearm and the hand's descendants).
  struct HandSet {
    int hand;
    std::vector<char> probe, into;
  };
  std::vector<HandSet> hands;
  for (Side side : {Side::Left, Side::Right}) {
    HandSet hs{rig.need(side == Side::Left ? Canon::LeftHand : Canon::RightHand), {}, {}};
    rig.hand_masks(side, hs.probe, hs.into);
    hands.push_back(std::move(hs));
  }
  std::vector<Mat4> world;
  for (int f = 0; f < m.frames; ++f) {
    forward_kinematics(s, m, f, world);
    // The grid only needs the triangles around the hands.
    std::vector<char> both(s.size(), 0);
    for (const auto& hs : hands)
      for (int j = 0; j < s.size(); ++j)
        both[j] |= hs.probe[j];
    q.set_pose_near(world, both, depth_radius);
    for (const auto& hs : hands) {
      float d = q.max_depth(hs.probe, hs.into, depth_radius);
      if (d > r.max_hand_depth) {
        r.max_hand_depth = d;
        r.worst_depth_frame = f;
      }
    }
    const auto& fr = a.frames[f];
    if (!fr.contacts.empty()) ++r.contact_frames;
    for (const auto& e : fr.contacts) {
      int hj = s.find(e.hand), oj = s.find(e.other);
      if (hj < 0 || oj < 0) {
        r.problem =
            "frame " + std::to_string(f) + ": unknown joint '" + (hj < 0 ? e.hand : e.other) + "'";
        return r;
      }
      for (const auto& p : e.pairs) {
        if (p.hand_vertex < 0 || p.other_vertex < 0 || p.hand_vertex >= c.mesh.vertex_count() ||
            p.other_vertex >= c.mesh.vertex_count()) {
          r.problem = "frame " + std::to_string(f) + ": vertex index out of range";
          return r;
        }
        // The hand vertex may be on a finger (a fist weighted to its finger bones).
        const int hg = q.group(p.hand_vertex);
        const bool in_hand = hg >= 0 && std::any_of(hands.begin(), hands.end(), [&](auto& hs) {
                               return hs.hand == hj && hs.probe[hg];
                             });
        if (!in_hand || q.group(p.other_vertex) != oj) {
          r.problem = "frame " + std::to_string(f) + ": pair (" + std::to_string(p.hand_vertex) +
                      ", " + std::to_string(p.other_vertex) + ") is not in groups " + e.hand +
                      " / " + e.other;
          return r;
        }
        float d = (q.positions()[p.hand_vertex] - q.positions()[p.other_vertex]).norm();
        r.max_pair_distance = std::max(r.max_pair_distance, d);
        ++r.pairs;
      }
    }
  }
  return r;
}

} // namespace tactile::gen
