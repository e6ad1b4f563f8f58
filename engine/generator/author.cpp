#include "engine/generator/author.h"

#include "engine/core/error.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tactile::gen {

// ---------------------------------------------------------------- Timeline

Pose interpolate(const Pose& a, const Pose& b, float u) {
  Pose p;
  p.local.resize(a.local.size());
  for (size_t j = 0; j < a.local.size(); ++j)
    p.local[j] = a.local[j].slerp(u, b.local[j]).normalized();
  p.hips_offset = (1 - u) * a.hips_offset + u * b.hips_offset;
  return p;
}

void Timeline::move(const Pose& to, float seconds) {
  segs_.push_back({current_, to, seconds, false, {}, {}});
  current_ = to;
}

void Timeline::hold(float seconds, const std::vector<ContactEntry>& contacts) {
  segs_.push_back({current_, current_, seconds, true, contacts, {}});
}

void Timeline::path(const std::vector<Pose>& keys, float seconds) {
  if (keys.empty()) return;
  Segment s{current_, keys.back(), seconds, false, {}, {}};
  s.chain.push_back(current_);
  s.chain.insert(s.chain.end(), keys.begin(), keys.end());
  segs_.push_back(std::move(s));
  current_ = keys.back();
}

float Timeline::duration() const {
  double t = 0;
  for (const auto& s : segs_)
    t += s.seconds;
  return float(t);
}

void Timeline::sample(std::vector<Pose>& poses, std::vector<FrameAnnotation>& frames) const {
  const double T = duration();
  const int n = int(std::lround(T * fps_)) + 1;
  poses.assign(n, current_);
  frames.assign(n, FrameAnnotation{});
  for (int f = 0; f < n; ++f) {
    const double t = std::min(double(f) / fps_, T);
    double start = 0;
    size_t k = 0;
    while (k + 1 < segs_.size() && t >= start + segs_[k].seconds)
      start += segs_[k++].seconds;
    if (segs_.empty()) continue;
    const Segment& s = segs_[k];
    if (s.hold) {
      poses[f] = s.from;
      frames[f].contacts = s.contacts;
    } else {
      float u = s.seconds > 0 ? float(std::clamp((t - start) / s.seconds, 0.0, 1.0)) : 1.0f;
      if (u >= 1.0f) {
        poses[f] = s.to;
      } else if (s.chain.empty()) {
        poses[f] = interpolate(s.from, s.to, ease(u));
      } else {
        float x = ease(u) * float(s.chain.size() - 1);
        int i = std::min(int(x), int(s.chain.size()) - 2);
        poses[f] = interpolate(s.chain[i], s.chain[i + 1], x - float(i));
      }
    }
  }
}

// ---------------------------------------------------------------- Author

std::vector<int> joints_of(const Rig& rig, const std::vector<Canon>& cs) {
  std::vector<int> out;
  for (Canon c : cs)
    if (rig.joint(c) >= 0) out.push_back(rig.joint(c));
  return out;
}

Author::Author(const Character& c) : rig_(c), query_(c) {
  for (int k = 0; k < 2; ++k) {
    const bool L = k == 0;
    Hand& h = hands_[k];
    h.joint = rig_.need(L ? Canon::LeftHand : Canon::RightHand);
    h.forearm = rig_.need(L ? Canon::LeftForeArm : Canon::RightForeArm);
    rig_.hand_masks(L ? Side::Left : Side::Right, h.probe, h.others);
    h.palm_normal_rest = Vec3(0, -1, 0);
    h.finger_rest = (rig_.rest_position(h.joint) - rig_.rest_position(h.forearm)).normalized();
    // Palm vertex: the hand's extreme point along the palm normal, over the middle of the palm
    // (20 % to 60 % of the hand length from the wrist): a flat palm touches there first.
    const Vec3 wrist = rig_.rest_position(h.joint);
    float length = 0;
    // The hand's vertices: those of the hand joint and of the joints below it (a fist or
    // mitten may be weighted to finger bones only). With fingers the palm window spans hand
    // and fingers: on the mannequin the hand's own vertices alone gave a palm vertex its clap
    // sank 10.9 mm from; characters without finger joints are unaffected.
    auto in_hand = [&](int v) { return query_.group(v) >= 0 && h.probe[query_.group(v)]; };
    for (int v = 0; v < c.mesh.vertex_count(); ++v)
      if (in_hand(v)) length = std::max(length, (rig_.rest_mesh()[v] - wrist).dot(h.finger_rest));
    if (length <= 0) throw Error(c.source_path, "the hand has no skinned vertices");
    float best = -std::numeric_limits<float>::max();
    for (int v = 0; v < c.mesh.vertex_count(); ++v) {
      if (!in_hand(v)) continue;
      const Vec3 d = rig_.rest_mesh()[v] - wrist;
      const float along = d.dot(h.finger_rest);
      if (along < 0.2f * length || along > 0.6f * length) continue;
      // Prefer the middle across the palm a little (ties on a flat palm).
      const Vec3 side = d - h.finger_rest * along - h.palm_normal_rest * d.dot(h.palm_normal_rest);
      const float score = d.dot(h.palm_normal_rest) - 0.05f * side.norm();
      if (score > best) {
        best = score;
        h.palm_vertex = v;
      }
    }
    if (h.palm_vertex < 0) throw Error(c.source_path, "the hand has no palm vertices");
  }
  compute_idle();
}

std::vector<Mat4> Author::world(const Pose& p) const {
  std::vector<Mat4> w;
  rig_.world(p, w);
  return w;
}

Vec3 Author::vertex(const Pose& p, int v) const {
  return skin_vertex(character(), v, world(p));
}

Vec3 Author::normal(const Pose& p, int v) const {
  const Character& c = character();
  auto w = world(p);
  Mat3 m = Mat3::Zero();
  for (int k = 0; k < Skin::kMaxInfluences && c.skin.weights[v][k] > 0; ++k) {
    int j = c.skin.joints[v][k];
    m += c.skin.weights[v][k] * (w[j] * c.skin.inverse_bind[j]).block<3, 3>(0, 0);
  }
  Vec3 n = m.inverse().transpose() * c.mesh.normals[v];
  return n.normalized();
}

int Author::surface_vertex(const Pose& p, const Vec3& origin, const Vec3& dir,
                           const std::vector<Canon>& parts) const {
  query_.set_pose(world(p));
  const auto js = joints_of(rig_, parts);
  const auto mask = query_.mask(js);
  auto hit = query_.raycast(origin, dir, mask);
  auto joint_mask = mask;
  if (!hit.found) {
    // A part that owns no triangle of its own (its skin weights shared with its neighbours, no
    // vertex at 0.5 or more): the ray may meet the parts next to it in the skeleton.
    const Skeleton& sk = character().skeleton;
    for (int j = 0; j < sk.size(); ++j)
      if (!mask[j] &&
          ((sk.parents[j] >= 0 && mask[sk.parents[j]]) ||
           std::any_of(js.begin(), js.end(), [&](int k) { return sk.parents[k] == j; })))
        joint_mask[j] = 1;
    hit = query_.raycast(origin, dir, joint_mask);
  }
  if (!hit.found)
    throw Error(character().source_path, "could not find the body surface for a contact target");
  const auto& tri = character().mesh.triangles[hit.triangle];
  int best = -1;
  float bd = std::numeric_limits<float>::max();
  for (uint32_t v : tri) {
    int g = query_.group(int(v));
    if (g < 0 || !joint_mask[g]) continue;
    float d = (query_.positions()[v] - hit.point).squaredNorm();
    if (d < bd) bd = d, best = int(v);
  }
  if (best < 0)
    for (int j : js) {
      int v = query_.nearest_in_group(hit.point, j);
      if (v < 0) continue;
      float d = (query_.positions()[v] - hit.point).squaredNorm();
      if (d < bd) bd = d, best = v;
    }
  if (best < 0) throw Error(character().source_path, "no vertex in the target body part");
  return best;
}

float Author::place_palm_at(Pose& p, Side s, const Vec3& point, const Vec3& n_surf,
                            const Vec3& finger_hint, const Vec3& pole, float standoff,
                            int hand_vertex) const {
  const Hand& h = hand(s);
  const int hv = hand_vertex >= 0 ? hand_vertex : h.palm_vertex;
  const Vec3 n_palm = -n_surf.normalized();
  Vec3 f = finger_hint - n_palm * n_palm.dot(finger_hint);
  if (f.norm() < 1e-4f) f = n_palm.unitOrthogonal();
  f.normalize();
  const Quat dh = frame_rotation(h.palm_normal_rest, h.finger_rest, n_palm, f);
  const Vec3 target = point + n_surf.normalized() * standoff;
  const Vec3 offset = dh * (rig_.rest_mesh()[h.palm_vertex] - rig_.rest_position(h.joint));
  Vec3 wrist = target - offset;
  float err = 0;
  for (int it = 0; it < 12; ++it) {
    rig_.solve_arm(p, s, wrist, pole, dh);
    Vec3 c = vertex(p, hv);
    Vec3 e = target - c;
    err = e.norm();
    if (err < 5e-5f) break;
    wrist += e;
  }
  return (vertex(p, hv) - point).norm();
}

float Author::place_palm(Pose& p, Side s, int tv, const Vec3& finger_hint, const Vec3& pole,
                         float standoff, int hand_vertex) const {
  float d = 0;
  for (int round = 0; round < 4; ++round) {
    Vec3 point = vertex(p, tv), n = normal(p, tv);
    d = place_palm_at(p, s, point, n, finger_hint, pole, standoff, hand_vertex);
    // The target moves only when it is on a part the arm moves; one round is then enough.
    if ((vertex(p, tv) - point).norm() < 2e-5f) break;
  }
  return d;
}

float Author::hand_depth(const Pose& p, Side s) const {
  const Hand& h = hand(s);
  query_.set_pose_near(world(p), h.probe, 0.03f * scale());
  return query_.max_depth(h.probe, h.others, 0.03f * scale());
}

std::vector<ContactEntry> Author::contact(const Pose& p, Side s, const std::vector<int>& others,
                                          float touch) const {
  query_.set_pose(world(p));
  const Hand& h = hand(s);
  const auto mask = query_.mask(others);
  const auto& P = query_.positions();
  Vec3 lo = Vec3::Constant(1e9f), hi = Vec3::Constant(-1e9f);
  std::vector<int> hv, ov;
  for (int v = 0; v < int(P.size()); ++v)
    if (query_.group(v) >= 0 && h.probe[query_.group(v)]) {
      hv.push_back(v);
      lo = lo.cwiseMin(P[v]);
      hi = hi.cwiseMax(P[v]);
    }
  lo -= Vec3::Constant(touch);
  hi += Vec3::Constant(touch);
  for (int v = 0; v < int(P.size()); ++v) {
    int g = query_.group(v);
    if (g >= 0 && mask[g] && (P[v].array() >= lo.array()).all() &&
        (P[v].array() <= hi.array()).all())
      ov.push_back(v);
  }
  struct Cand {
    float d;
    int a, b;
  };
  std::vector<Cand> cands;
  for (int a : hv) {
    int best = -1;
    float bd = touch * touch;
    for (int b : ov) {
      float d = (P[a] - P[b]).squaredNorm();
      if (d < bd) bd = d, best = b;
    }
    if (best >= 0) cands.push_back({std::sqrt(bd), a, best});
  }
  std::sort(cands.begin(), cands.end(), [](const Cand& x, const Cand& y) {
    return x.d != y.d ? x.d < y.d : x.a != y.a ? x.a < y.a : x.b < y.b;
  });
  if (cands.size() > 8) cands.resize(8);
  if (cands.empty())
    throw Error(character().source_path,
                "could not place the " + character().skeleton.names[h.joint] +
                    " contact (no vertex pair within " + millimetres(touch) + ")");
  std::vector<ContactEntry> out;
  for (const auto& c : cands) {
    const std::string other = character().skeleton.names[query_.group(c.b)];
    auto it = std::find_if(out.begin(), out.end(), [&](auto& e) { return e.other == other; });
    if (it == out.end()) {
      out.push_back({character().skeleton.names[h.joint], other, {}});
      it = out.end() - 1;
    }
    it->pairs.push_back({c.a, c.b, c.d});
  }
  std::sort(out.begin(), out.end(), [](auto& x, auto& y) { return x.other < y.other; });
  return out;
}

bool Author::deepest(const Pose& p, Side s, const std::vector<char>& into, Deepest& out) const {
  const Hand& h = hand(s);
  const float radius = 0.03f * scale();
  query_.set_pose_near(world(p), h.probe, radius);
  const auto& P = query_.positions();
  bool found = false;
  Vec3 at = Vec3::Zero();
  for (int v = 0; v < int(P.size()); ++v) {
    int g = query_.group(v);
    if (g < 0 || !h.probe[g]) continue;
    auto hit = query_.closest(P[v], into, radius);
    if (hit.found && (!found || hit.distance < out.distance)) {
      found = true;
      out.hand_vertex = v;
      out.distance = hit.distance;
      at = hit.point;
    }
  }
  if (!found) return false;
  // The nearest vertex of the touched parts to that surface point.
  float bd = std::numeric_limits<float>::max();
  for (int v = 0; v < int(P.size()); ++v) {
    int g = query_.group(v);
    if (g < 0 || !into[g]) continue;
    float d = (P[v] - at).squaredNorm();
    if (d < bd) bd = d, out.other_vertex = v;
  }
  return out.other_vertex >= 0;
}

std::vector<ContactEntry> Author::touch(Pose& p, Side s, int tv, const Vec3& finger_hint,
                                        const Vec3& pole, const std::vector<int>& others,
                                        float* reach_gap) const {
  const Hand& h = hand(s);
  const Vec3 n0 = normal(p, tv); // the hand keeps the orientation of the first target
  const float standoff = 0.0006f * scale();
  // The touched part always counts (a ray may have met a neighbour of the parts asked for).
  std::vector<int> parts = others;
  if (query_.group(tv) >= 0 &&
      std::find(parts.begin(), parts.end(), query_.group(tv)) == parts.end())
    parts.push_back(query_.group(tv));
  int hv = h.palm_vertex, target = tv;
  float first_gap = 0;
  struct Round {
    Pose pose;
    float depth; // of the hand's deepest vertex into the body (0 when none within reach)
  };
  std::vector<Round> rounds;
  for (int round = 0; round < 6; ++round) {
    float gap = 0;
    for (int it = 0; it < 3; ++it)
      gap = place_palm_at(p, s, vertex(p, target), n0, finger_hint, pole, standoff, hv);
    if (round == 0) first_gap = gap;
    Deepest d;
    const bool near = deepest(p, s, h.others, d);
    rounds.push_back({p, near ? std::max(0.0f, -d.distance) : 0.0f});
    if (!near || d.distance >= -0.0015f * scale()) break;
    hv = d.hand_vertex;
    target = d.other_vertex;
  }
  if (reach_gap) *reach_gap = first_gap;
  try {
    return contact(p, s, parts);
  } catch (const Cancelled&) {
    throw;
  } catch (const Error&) {
    // Driving each round's deepest vertex onto the body can cycle between vertices on a
    // coarse or curved mesh and end on a pose without a touching pair: take the shallowest
    // round that has one.
    std::vector<size_t> order(rounds.size());
    for (size_t k = 0; k < order.size(); ++k)
      order[k] = k;
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t x, size_t y) { return rounds[x].depth < rounds[y].depth; });
    for (size_t k : order) {
      try {
        auto entries = contact(rounds[k].pose, s, parts);
        p = rounds[k].pose;
        return entries;
      } catch (const Error&) {
      }
    }
    if (first_gap > 0.002f * scale())
      throw Error(character().source_path,
                  "could not place the " + character().skeleton.names[h.joint] +
                      " contact: the target is out of the arm's reach (the hand stays " +
                      millimetres(first_gap) + " short of it)");
    throw;
  }
}

void Author::compute_idle() {
  // Arms hang down, swung 6 degrees forward, elbows bent 12 degrees; the abduction angle is
  // the steepest that keeps the arm 1.2 cm (scaled) away from the torso and legs.
  std::vector<int> body =
      joints_of(rig_, {Canon::Hips, Canon::Spine, Canon::Spine1, Canon::Spine2, Canon::LeftUpLeg,
                       Canon::RightUpLeg, Canon::LeftLeg, Canon::RightLeg});
  const auto body_mask = query_.mask(body);
  auto arm_pose = [&](float down) {
    Pose p = rig_.rest_pose();
    std::vector<std::pair<Canon, Quat>> d;
    for (int k = 0; k < 2; ++k) {
      const bool L = k == 0;
      Quat arm = axis_angle(Vec3::UnitX(), -6.0f) * axis_angle(Vec3::UnitZ(), L ? -down : down);
      Vec3 hinge = arm * Vec3(0, L ? -1.0f : 1.0f, 0);
      Quat fore = axis_angle(hinge, 12.0f) * arm;
      d.push_back({L ? Canon::LeftArm : Canon::RightArm, arm});
      d.push_back({L ? Canon::LeftForeArm : Canon::RightForeArm, fore});
      d.push_back({L ? Canon::LeftHand : Canon::RightHand, fore});
    }
    rig_.set_deltas(p, d);
    return p;
  };
  std::vector<char> arm_mask(character().skeleton.size(), 0);
  for (const Hand& h : hands_)
    for (int j = 0; j < int(arm_mask.size()); ++j)
      arm_mask[j] |= h.probe[j];
  // Forearms and hands (the upper arm always meets the torso at the armpit).
  for (Canon a : {Canon::LeftForeArm, Canon::RightForeArm})
    if (rig_.joint(a) >= 0) arm_mask[rig_.joint(a)] = 1;
  const float need = 0.012f * scale();
  for (float down = 78.0f; down >= 30.0f; down -= 3.0f) {
    Pose p = arm_pose(down);
    query_.set_pose(world(p));
    float clear = 1e9f;
    const auto& P = query_.positions();
    for (int v = 0; v < int(P.size()); ++v) {
      int g = query_.group(v);
      if (g < 0 || !arm_mask[g]) continue;
      auto hit = query_.closest(P[v], body_mask, 0.05f * scale());
      if (hit.found) clear = std::min(clear, hit.distance);
    }
    idle_ = p;
    if (clear >= need) return;
  }
}

} // namespace tactile::gen
