#include "retarget/contacts/reach_gate.h"

#include "engine/core/error.h"
#include "retarget/contacts/vertex_groups.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <utility>

namespace tactile {

namespace {

void add_name(std::vector<std::string>& names, const std::string& name) {
  if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
}

float mean_gap_share(const std::vector<TargetPair>& p, const std::vector<Vec3>& pos, float h,
                     const char* side = "target") {
  double gap = 0;
  for (const TargetPair& q : p) {
    if (q.a >= pos.size() || q.b >= pos.size())
      throw Error(std::string("reach gate: ") + side + " vertex " +
                  std::to_string(std::max(q.a, q.b)) + " outside the " + side + " mesh (" +
                  std::to_string(pos.size()) + " vertices)");
    gap += (pos[q.a] - pos[q.b]).norm();
  }
  return p.empty() ? 0.0f : float(gap / double(p.size())) / h;
}

uint32_t nearest_of(const std::vector<uint32_t>& candidates, const std::vector<Vec3>& pos,
                    const Vec3& x) {
  uint32_t best = candidates.front();
  float bd = (pos[best] - x).squaredNorm();
  for (uint32_t v : candidates) {
    const float d = (pos[v] - x).squaredNorm();
    if (d < bd) {
      bd = d;
      best = v;
    }
  }
  return best;
}

} // namespace

ReachGateResult reachable_target_pairs(const ContactAnalysis& a, const std::vector<uint32_t>& corr,
                                       const CanonRig& target_rig,
                                       const std::vector<CanonPose>& copy_poses,
                                       const ReachGateSettings& s, const ReachGateSource& source) {
  const int n = a.frames();
  if (int(copy_poses.size()) < n)
    throw Error("reach gate: " + std::to_string(copy_poses.size()) + " copy poses for " +
                std::to_string(n) + " contact frames");
  const bool own = source.rig && source.poses;
  if (own && (int(source.poses->size()) < n || !(source.rig->height > 0)))
    throw Error("reach gate: " + std::to_string(source.poses->size()) + " source poses for " +
                std::to_string(n) + " contact frames, or a source without height");
  const float h = target_rig.height;
  const float slide_share = std::min(s.slide_gap_share, s.max_gap_share);
  const bool gate = s.max_gap_share > 0;
  ReachGateResult r;
  r.pairs.resize(n);
  r.measured.resize(n);
  r.gap_share.resize(n);
  r.enforced.resize(n);
  r.was_slid.resize(n);
  r.contact_pairs.resize(n);

  // Pass 1: the correspondence's pairs, their gaps, and the episodes (runs of consecutive frames
  // with the same hand-part contact).
  std::vector<std::vector<std::vector<TargetPair>>> plain(n);
  std::vector<std::vector<int>> episode_of(n);
  std::vector<std::vector<float>> episode_gaps;
  std::vector<std::vector<float>> source_gap(n); // the source's own, share of its height
  std::map<std::pair<int, int>, int> open;       // (hand, other) -> episode id, at frame f - 1
  std::vector<Vec3> pos, spos;
  for (int f = 0; f < n; ++f) {
    std::map<std::pair<int, int>, int> now;
    if (!a.self[f].empty()) {
      canon_skin(target_rig, canon_fk(target_rig, copy_poses[f]), pos);
      if (own) canon_skin(*source.rig, canon_fk(*source.rig, (*source.poses)[size_t(f)]), spos);
    }
    for (const SelfContact& c : a.self[f]) {
      plain[f].push_back(transfer_pairs(c, corr));
      float sg = 0;
      if (own) {
        std::vector<TargetPair> sp;
        for (const ContactVertexPair& q : c.pairs)
          sp.push_back({q.hand, q.other});
        sg = mean_gap_share(sp, spos, source.rig->height, "source");
      }
      source_gap[f].push_back(sg);
      r.gap_share[f].push_back(std::max(0.0f, mean_gap_share(plain[f].back(), pos, h) - sg));
      const auto key = std::make_pair(c.hand, c.other);
      int id;
      if (const auto it = open.find(key); it != open.end()) {
        id = it->second;
      } else if (const auto jt = now.find(key); jt != now.end()) {
        id = jt->second; // the same pair of parts twice in a frame: one episode
      } else {
        id = int(episode_gaps.size());
        episode_gaps.emplace_back();
      }
      now[key] = id;
      episode_of[f].push_back(id);
      if (!plain[f].back().empty()) episode_gaps[id].push_back(r.gap_share[f].back());
    }
    open = std::move(now);
  }
  std::vector<bool> slide_episode(episode_gaps.size(), false);
  if (gate && s.slide)
    for (size_t e = 0; e < episode_gaps.size(); ++e) {
      auto& g = episode_gaps[e];
      if (g.empty()) continue;
      std::nth_element(g.begin(), g.begin() + g.size() / 2, g.end());
      slide_episode[e] = g[g.size() / 2] > slide_share;
    }

  // Pass 2: slide the out-of-reach episodes, gate every contact, gather the pairs.
  // The target's vertex groups (vertex_groups.h): where a slid contact may land.
  std::array<std::vector<uint32_t>, kCanonCount> owned;
  if (std::find(slide_episode.begin(), slide_episode.end(), true) != slide_episode.end())
    owned = build_vertex_groups(target_rig, {}).vertices;
  std::map<std::pair<int, uint32_t>, uint32_t> slid_to; // (episode, hand vertex) -> other vertex
  for (int f = 0; f < n; ++f) {
    if (a.self[f].empty()) continue;
    ++r.contact_frames;
    bool dropped_here = false, slid_here = false, posed = false;
    for (size_t k = 0; k < a.self[f].size(); ++k) {
      const SelfContact& c = a.self[f][k];
      std::vector<TargetPair> p = std::move(plain[f][k]);
      const bool slide = slide_episode[size_t(episode_of[f][k])] && c.other >= 0 &&
                         c.other < kCanonCount && !owned[size_t(c.other)].empty() && !p.empty();
      r.was_slid[f].push_back(slide);
      r.enforced[f].push_back(true);
      if (slide) {
        if (!posed) canon_skin(target_rig, canon_fk(target_rig, copy_poses[f]), pos);
        posed = true;
        const float from = r.gap_share[f][k];
        for (TargetPair& q : p) {
          const auto key = std::make_pair(episode_of[f][k], q.a);
          auto it = slid_to.find(key);
          if (it == slid_to.end())
            it = slid_to.emplace(key, nearest_of(owned[size_t(c.other)], pos, pos[q.a])).first;
          q.b = it->second;
        }
        r.gap_share[f][k] = std::max(0.0f, mean_gap_share(p, pos, h) - source_gap[f][k]);
        ++r.slid;
        if (!slid_here) ++r.slid_frames;
        slid_here = true;
        r.min_slid_from = r.min_slid_from > 0 ? std::min(r.min_slid_from, from) : from;
        r.max_slid_from = std::max(r.max_slid_from, from);
        r.max_slid_to = std::max(r.max_slid_to, r.gap_share[f][k]);
        add_name(r.slid_names, contact_name(c));
      }
      r.measured[f].insert(r.measured[f].end(), p.begin(), p.end());
      r.contact_pairs[f].push_back(p);
      if (p.empty()) continue;
      ++r.contacts;
      const float share = r.gap_share[f][k];
      if (gate && share > s.max_gap_share) {
        ++r.dropped;
        r.enforced[f].back() = false;
        if (!dropped_here) ++r.dropped_frames;
        dropped_here = true;
        r.min_dropped_gap = r.min_dropped_gap > 0 ? std::min(r.min_dropped_gap, share) : share;
        r.max_dropped_gap = std::max(r.max_dropped_gap, share);
        add_name(r.dropped_names, contact_name(c));
        continue;
      }
      r.max_kept_gap = std::max(r.max_kept_gap, share);
      r.pairs[f].insert(r.pairs[f].end(), p.begin(), p.end());
    }
  }
  return r;
}

// "21-23 % of its height apart in the copy pose (0.399-0.457 in file units)", one figure of
// each when the range rounds to one.
std::string gap_range(float lo, float hi, float height) {
  char pct[64], units[64];
  if (std::lround(100.0 * lo) == std::lround(100.0 * hi))
    std::snprintf(pct, sizeof pct, "%.0f", 100.0 * hi);
  else
    std::snprintf(pct, sizeof pct, "%.0f-%.0f", 100.0 * lo, 100.0 * hi);
  char a[32], b[32];
  std::snprintf(a, sizeof a, "%.3g", lo * height);
  std::snprintf(b, sizeof b, "%.3g", hi * height);
  if (std::string(a) == b)
    std::snprintf(units, sizeof units, "%s", b);
  else
    std::snprintf(units, sizeof units, "%s-%s", a, b);
  return std::string(pct) + " % of its height apart in the copy pose (" + units + " in file units)";
}

std::vector<std::string> describe_reach_gate(const ReachGateResult& r,
                                             const std::string& target_path, float target_height) {
  auto list = [](const std::vector<std::string>& names) {
    std::string out;
    for (const std::string& s : names)
      out += (out.empty() ? "" : ", ") + s;
    return out;
  };
  std::vector<std::string> out;
  char buf[200];
  if (r.slid > 0) {
    const bool one = r.slid_names.size() == 1;
    std::snprintf(buf, sizeof buf,
                  " in %d of %d contact frames: too far for its proportions, so the hand "
                  "keeps to the nearest point of the same part instead (gaps now at most %.0f %%)",
                  r.slid_frames, r.contact_frames, 100.0 * r.max_slid_to);
    out.push_back(target_path + ": " + (one ? "contact " : "contacts ") + list(r.slid_names) +
                  (one ? " is " : " are ") +
                  gap_range(r.min_slid_from, r.max_slid_from, target_height) + buf);
  }
  if (r.dropped > 0) {
    const bool one = r.dropped_names.size() == 1;
    std::snprintf(buf, sizeof buf,
                  " in %d of %d contact frames: out of reach for its proportions%s, not enforced "
                  "there (the contact metric still counts them)",
                  r.dropped_frames, r.contact_frames, r.slid > 0 ? " even so" : "");
    out.push_back(target_path + ": " + (one ? "contact " : "contacts ") + list(r.dropped_names) +
                  (one ? " is " : " are ") +
                  gap_range(r.min_dropped_gap, r.max_dropped_gap, target_height) + buf);
  }
  return out;
}

} // namespace tactile
