#include "retarget/contacts/reach_gate.h"

#include "engine/core/error.h"

#include <algorithm>
#include <cstdio>

namespace tactile {

ReachGateResult reachable_target_pairs(const ContactAnalysis& a, const std::vector<uint32_t>& corr,
                                       const CanonRig& target_rig,
                                       const std::vector<CanonPose>& copy_poses,
                                       const ReachGateSettings& s) {
  const int n = a.frames();
  if (int(copy_poses.size()) < n)
    throw Error("reach gate: " + std::to_string(copy_poses.size()) + " copy poses for " +
                std::to_string(n) + " contact frames");
  ReachGateResult r;
  r.pairs.resize(n);
  r.gap_share.resize(n);
  r.enforced.resize(n);
  std::vector<Vec3> pos;
  for (int f = 0; f < n; ++f) {
    if (a.self[f].empty()) continue;
    ++r.contact_frames;
    bool dropped_here = false;
    canon_skin(target_rig, canon_fk(target_rig, copy_poses[f]), pos);
    for (const SelfContact& c : a.self[f]) {
      std::vector<TargetPair> p = transfer_pairs(c, corr);
      r.gap_share[f].push_back(0.0f);
      r.enforced[f].push_back(true);
      if (p.empty()) continue;
      double gap = 0;
      for (const TargetPair& q : p) {
        if (q.a >= pos.size() || q.b >= pos.size())
          throw Error("reach gate: target vertex " + std::to_string(std::max(q.a, q.b)) +
                      " outside the target mesh (" + std::to_string(pos.size()) + " vertices)");
        gap += (pos[q.a] - pos[q.b]).norm();
      }
      const float share = float(gap / double(p.size())) / target_rig.height;
      r.gap_share[f].back() = share;
      ++r.contacts;
      if (s.max_gap_share > 0 && share > s.max_gap_share) {
        ++r.dropped;
        r.enforced[f].back() = false;
        if (!dropped_here) ++r.dropped_frames;
        dropped_here = true;
        r.min_dropped_gap = r.min_dropped_gap > 0 ? std::min(r.min_dropped_gap, share) : share;
        r.max_dropped_gap = std::max(r.max_dropped_gap, share);
        const std::string name = contact_name(c);
        if (std::find(r.dropped_names.begin(), r.dropped_names.end(), name) ==
            r.dropped_names.end())
          r.dropped_names.push_back(name);
        continue;
      }
      r.max_kept_gap = std::max(r.max_kept_gap, share);
      r.pairs[f].insert(r.pairs[f].end(), p.begin(), p.end());
    }
  }
  return r;
}

std::string describe_dropped_contacts(const ReachGateResult& r, const std::string& target_path,
                                      float target_height) {
  if (r.dropped == 0) return {};
  std::string names;
  for (const std::string& s : r.dropped_names)
    names += (names.empty() ? "" : ", ") + s;
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "%s %s %s %.0f-%.0f %% of its height apart in the copy pose (%.3g-%.3g in file "
                "units) in %d of %d contact frames: out of reach for its proportions, not "
                "enforced there (the contact metric still counts them)",
                r.dropped_names.size() == 1 ? "contact" : "contacts", names.c_str(),
                r.dropped_names.size() == 1 ? "is" : "are", 100.0 * r.min_dropped_gap,
                100.0 * r.max_dropped_gap, r.min_dropped_gap * target_height,
                r.max_dropped_gap * target_height, r.dropped_frames, r.contact_frames);
  return target_path + ": " + buf;
}

} // namespace tactile
