// Internal to engine/generator: the tools motions are written with.
//
// Timeline: key poses joined by eased moves (smoothstep in joint space: slerp of the local
// rotations, lerp of the hips offset) and exact holds; each hold carries the contacts that are
// true during it. Author: the character's idle pose (arms down, clear of the body), palm
// placement (two-bone IK for the wrist, hand orientation from the wanted palm normal and finger
// direction, then a few rounds of "skin the contact vertex, move the wrist by the remaining
// error" so that the palm vertex lands on the target vertex; the stand-off grows when another
// hand vertex would sink into the body), and the vertex pairs of a contact at a pose.
#pragma once

#include "engine/generator/annotation.h"
#include "engine/generator/body_query.h"
#include "engine/generator/rig.h"

#include <functional>
#include <string>
#include <vector>

namespace tactile::gen {

class Timeline {
public:
  explicit Timeline(const Pose& start, float fps = 30.0f) : fps_(fps), current_(start) {}
  /// Eases from the current pose to `to` over `seconds`.
  void move(const Pose& to, float seconds);
  /// Eases along a chain of poses (the current pose, then `keys`) over `seconds`: one
  /// smoothstep over the whole chain, joint-space interpolation between neighbouring keys.
  /// Dense IK keys make a Cartesian path (e.g. a palm moving straight onto a surface).
  void path(const std::vector<Pose>& keys, float seconds);
  /// Holds the current pose; its frames carry `contacts`.
  void hold(float seconds, const std::vector<ContactEntry>& contacts = {});
  const Pose& current() const { return current_; }
  float duration() const;
  /// Samples every frame (t = f / fps, the last frame at the end).
  void sample(std::vector<Pose>& poses, std::vector<FrameAnnotation>& frames) const;

private:
  struct Segment {
    Pose from, to;
    float seconds;
    bool hold;
    std::vector<ContactEntry> contacts;
    std::vector<Pose> chain; // path segments: from, keys...; `to` is the last key
  };
  float fps_;
  Pose current_;
  std::vector<Segment> segs_;
};

/// Joint-space interpolation of two poses.
Pose interpolate(const Pose& a, const Pose& b, float u);
/// Ease in/out (smoothstep).
inline float ease(float u) {
  return u * u * (3.0f - 2.0f * u);
}

class Author {
public:
  explicit Author(const Character& c);

  const Rig& rig() const { return rig_; }
  const Character& character() const { return rig_.character(); }
  float height() const { return rig_.height(); }
  /// Metres per "average adult metre": lengths scale with the character.
  float scale() const { return rig_.height() / 1.75f; }

  /// Arms down beside the body, elbows slightly bent, palms towards the thighs; the arm
  /// abduction is the smallest that keeps the arms 1.2 cm (scaled) clear of the body.
  const Pose& idle() const { return idle_; }

  struct Hand {
    int joint = -1, forearm = -1;
    int palm_vertex = -1;     ///< the vertex that touches in palm contacts
    Vec3 palm_normal_rest;    ///< out of the palm, bind pose (world)
    Vec3 finger_rest;         ///< wrist to fingertips, bind pose (world)
    std::vector<char> probe;  ///< the hand's own groups (hand and fingers)
    std::vector<char> others; ///< every part it can sink into
  };
  const Hand& hand(Side s) const { return hands_[s == Side::Left ? 0 : 1]; }

  /// World matrices of a pose.
  std::vector<Mat4> world(const Pose& p) const;
  /// Skinned position of vertex v in pose p.
  Vec3 vertex(const Pose& p, int v) const;
  /// The body vertex (group in `parts`) nearest the first hit of a ray on those parts in pose
  /// p; when the ray misses those parts, on them and their skeleton neighbours (parent,
  /// children). Throws tactile::Error when it misses those too.
  int surface_vertex(const Pose& p, const Vec3& origin, const Vec3& dir,
                     const std::vector<Canon>& parts) const;
  /// Posed unit normal of vertex v.
  Vec3 normal(const Pose& p, int v) const;

  /// Puts side s's palm vertex `standoff` outside `point` (normal `surface_normal`), palm facing
  /// the surface, fingers towards `finger_hint` (projected on the tangent plane), elbow towards
  /// `pole`. The target may move with the pose (target_vertex >= 0: re-skinned every round).
  /// Returns the final distance between the palm vertex and the target point.
  /// `hand_vertex` < 0 means the palm vertex; any other hand vertex can be the one driven onto
  /// the target (the hand's orientation still comes from the surface normal).
  float place_palm(Pose& p, Side s, int target_vertex, const Vec3& finger_hint, const Vec3& pole,
                   float standoff = 0.0008f, int hand_vertex = -1) const;
  float place_palm_at(Pose& p, Side s, const Vec3& point, const Vec3& surface_normal,
                      const Vec3& finger_hint, const Vec3& pole, float standoff = 0.0008f,
                      int hand_vertex = -1) const;

  /// The hand vertex of side s deepest into (or closest to) the parts `into` in pose p, within
  /// 3 cm (scaled): its signed distance, the nearest vertex of those parts to its closest
  /// surface point. Returns false when no part is that close.
  struct Deepest {
    int hand_vertex = -1, other_vertex = -1;
    float distance = 0;
  };
  bool deepest(const Pose& p, Side s, const std::vector<char>& into, Deepest& out) const;

  /// Deepest penetration of side s's hand into the rest of the body in pose p.
  float hand_depth(const Pose& p, Side s) const;
  /// The contact between side s's hand and the parts `others` in pose p: up to 8 vertex pairs
  /// (distinct hand vertices) closer than `touch`, grouped by the other vertex's joint.
  /// Throws tactile::Error when there is none (the placement failed).
  std::vector<ContactEntry> contact(const Pose& p, Side s, const std::vector<int>& others,
                                    float touch = 0.004f) const;
  /// Places the palm on a body vertex; while another hand vertex sinks more than 1.5 mm
  /// (scaled) into the body, that vertex becomes the contact vertex, driven onto the nearest
  /// body vertex (so the touching points are mesh vertices); returns the contact entries.
  /// The target vertex's own part is always one of `others`. When the last round has no
  /// touching pair, the shallowest round that has one is taken. *reach_gap receives how far the
  /// palm vertex stayed from the target in the first round (> 0: out of the arm's reach).
  std::vector<ContactEntry> touch(Pose& p, Side s, int target_vertex, const Vec3& finger_hint,
                                  const Vec3& pole, const std::vector<int>& others,
                                  float* reach_gap = nullptr) const;

private:
  Rig rig_;
  mutable BodyQuery query_;
  Pose idle_;
  Hand hands_[2];
  void compute_idle();
};

/// Joint indices of canonical joints (skipping absent ones).
std::vector<int> joints_of(const Rig& rig, const std::vector<Canon>& cs);

} // namespace tactile::gen
