#include "app/viewer/result_overlays.h"

#include "engine/core/error.h"
#include "retarget/contacts/foot_contacts.h"

#include <cmath>
#include <cstdio>

namespace tactile::viewer {

int ContactKinds::id(int hand, int other) {
  auto it = ids_.find({hand, other});
  if (it == ids_.end()) it = ids_.emplace(std::make_pair(hand, other), int(ids_.size())).first;
  return it->second;
}

std::array<std::vector<int>, 2> foot_vertex_sets(const Character& c, const HumanoidMap& map) {
  std::array<std::vector<int>, 2> out;
  if (c.skin.joints.empty()) return out;
  const Canon feet[2][2] = {{Canon::LeftFoot, Canon::LeftToeBase},
                            {Canon::RightFoot, Canon::RightToeBase}};
  for (int side = 0; side < 2; ++side) {
    std::vector<int> joints;
    for (Canon k : feet[side])
      if (map.has(k)) joints.push_back(map[k]);
    if (!joints.empty()) out[size_t(side)] = render::vertices_weighted_to(c.skin, joints, 0.5f);
  }
  return out;
}

namespace {

std::array<bool, 2> feet_at(const FootContacts& fc, int f) {
  if (f < 0 || f >= fc.frames()) return {false, false};
  return {fc.contact(f, FootJoint::LeftHeel) || fc.contact(f, FootJoint::LeftToe),
          fc.contact(f, FootJoint::RightHeel) || fc.contact(f, FootJoint::RightToe)};
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

} // namespace

std::vector<render::FrameOverlay> source_overlays(const Retargeter& rt, ContactKinds& kinds) {
  const ContactAnalysis& ca = rt.contacts();
  const int n = rt.source_motion().frames;
  std::vector<render::FrameOverlay> out(static_cast<size_t>(n));
  for (int f = 0; f < n; ++f) {
    auto& fo = out[size_t(f)];
    if (f < ca.frames())
      for (const SelfContact& c : ca.self[size_t(f)])
        for (const auto& p : c.pairs)
          fo.contacts.push_back({kinds.id(c.hand, c.other), int(p.hand), int(p.other)});
    fo.foot_contact = feet_at(ca.feet, f);
  }
  return out;
}

std::vector<render::FrameOverlay> target_overlays(const Retargeter& rt, const RetargetResult& r,
                                                  ContactKinds& kinds,
                                                  std::vector<std::string>* warnings) {
  const ContactAnalysis& ca = rt.contacts();
  const auto& pairs = rt.target_pairs();
  const double src_fps = rt.source_motion().fps;
  FootContacts feet;
  try {
    feet = detect_foot_contacts(rt.target().skeleton, rt.target_rig(), r.motion);
  } catch (const Error& e) {
    if (warnings)
      warnings->push_back("no foot contacts drawn on the target: " + std::string(e.what()));
  }
  std::vector<render::FrameOverlay> out(static_cast<size_t>(r.motion.frames));
  for (int f = 0; f < r.motion.frames; ++f) {
    auto& fo = out[size_t(f)];
    const int sf = int(std::lround(f / double(r.motion.fps) * src_fps));
    if (sf >= 0 && sf < ca.frames() && sf < int(pairs.size())) {
      size_t k = 0;
      for (const SelfContact& c : ca.self[size_t(sf)]) {
        const int id = kinds.id(c.hand, c.other);
        for (size_t q = 0; q < c.pairs.size() && k < pairs[size_t(sf)].size(); ++q, ++k)
          fo.contacts.push_back({id, int(pairs[size_t(sf)][k].a), int(pairs[size_t(sf)][k].b)});
      }
    }
    if (f < int(r.penetrating.size()))
      for (const auto& tp : r.penetrating[size_t(f)]) {
        fo.penetrating_triangles.push_back(int(tp.first));
        fo.penetrating_triangles.push_back(int(tp.second));
      }
    fo.foot_contact = feet_at(feet, f);
  }
  return out;
}

std::vector<std::string> metric_lines(const Metrics& m) {
  const std::string contact = std::isnan(m.contact_error) ? "n/a" : fmt("%.4f", m.contact_error);
  return {"pen " + fmt("%.4f", m.penetration) + "  contact err " + contact,
          "foot acc " + fmt("%.3f", m.foot_accuracy) + "  pos err " +
              fmt("%.3g", m.position_error)};
}

} // namespace tactile::viewer
