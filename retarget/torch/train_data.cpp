#include "retarget/torch/train_data.h"

#include "engine/core/error.h"
#include "engine/humanoid/humanoid.h"
#include "retarget/contacts/contact_analysis.h"
#include "retarget/torch/network_features.h"

#include <algorithm>
#include <cmath>

namespace tactile::net {

namespace {

bool needs_table(const EnergyWeights& w) {
  return w.beta > 0 && w.geodesic && w.geodesic_strength > 0;
}

// Every other frame of a prepared motion (the half-rate copy).
PreparedMotion half_rate(const PreparedMotion& m) {
  PreparedMotion h;
  h.label = m.label + "@" + std::to_string(int(std::lround(m.fps / 2)));
  h.rig = m.rig;
  h.fps = m.fps / 2;
  h.contact_features = m.contact_features;
  h.weight = m.weight;
  for (size_t f = 0; f < m.poses.size(); f += 2) {
    h.poses.push_back(m.poses[f]);
    h.contacts.push_back(m.contacts[f]);
    h.feet.push_back(m.feet[f]);
    h.contact_frames += m.contacts[f].empty() ? 0 : 1;
  }
  return h;
}

} // namespace

TrainingSet::TrainingSet(const std::vector<TrainSource>& sources,
                         const std::vector<TrainTarget>& targets, const EnergyWeights& weights,
                         const ProgressFn& progress) {
  int total = 0, done = 0;
  for (const auto& s : sources)
    total += int(s.motions.size());
  total += int(targets.size());
  auto tick = [&](const std::string& what) {
    report_progress(progress, total ? double(done++) / total : 1.0, what);
  };
  std::vector<double> weight;
  for (const TrainSource& s : sources) {
    HumanoidMap map = map_humanoid(s.character.skeleton);
    for (const Motion& original : s.motions) {
      tick("analysing " + s.label + " " + original.name);
      if (original.frames < 2) continue;
      Motion m = original.fps > 60.5f ? resample(original, 60.0f) : original;
      PreparedMotion p;
      p.label = s.label + ":" + m.name;
      p.fps = m.fps;
      // Unplanted, as when the shipped weights were trained (canon_rig.h "Planted rest"), so
      // the README's training command reproduces them.
      p.rig = build_source_rig(s.character, map, m, /*plant=*/false);
      p.poses = canon_poses_from_motion(s.character.skeleton, p.rig, m);
      FootContacts feet;
      p.contacts.assign(m.frames, {});
      if (s.character.has_mesh()) {
        ContactAnalysis a = analyze_contacts(s.character, p.rig, m);
        feet = a.feet;
        std::vector<CorrespondenceFeature> features;
        for (int f = 0; f < m.frames; ++f) {
          for (const SelfContact& c : a.self[f])
            for (const ContactVertexPair& q : c.pairs)
              p.contacts[f].emplace_back(q.hand, q.other);
          if (p.contacts[f].empty()) continue;
          ++p.contact_frames;
          if (features.empty()) features = correspondence_features(p.rig);
          for (auto [i, j] : p.contacts[f]) {
            p.contact_features[i] = features.at(i);
            p.contact_features[j] = features.at(j);
          }
        }
      } else {
        feet = detect_foot_contacts(s.character.skeleton, p.rig, m);
      }
      p.feet.resize(m.frames);
      for (int f = 0; f < m.frames; ++f)
        for (int j = 0; j < 4; ++j)
          p.feet[f][j] = feet.flags[f][j] != 0;
      p.weight = s.weight * std::sqrt(double(m.frames));
      if (p.fps >= 50.0f) {
        PreparedMotion h = half_rate(p);
        h.weight = p.weight * 0.5;
        p.weight *= 0.5;
        motions_.push_back(std::move(h));
      }
      motions_.push_back(std::move(p));
    }
  }
  if (motions_.empty()) throw Error("training: no usable source motion (2 frames or more)");
  for (const auto& m : motions_)
    weight.push_back(m.weight);
  pick_ = std::discrete_distribution<int>(weight.begin(), weight.end());
  std::vector<double> contact_weight;
  bool any_contact = false;
  contact_frame_list_.assign(motions_.size(), {});
  for (size_t i = 0; i < motions_.size(); ++i) {
    for (int f = 0; f < int(motions_[i].contacts.size()); ++f)
      if (!motions_[i].contacts[f].empty()) contact_frame_list_[i].push_back(f);
    any_contact |= !contact_frame_list_[i].empty();
    contact_weight.push_back(contact_frame_list_[i].empty() ? 0.0 : motions_[i].weight);
  }
  if (any_contact)
    pick_contact_ = std::discrete_distribution<int>(contact_weight.begin(), contact_weight.end());
  else
    contact_frame_list_.clear(); // draw() then ignores contact_windows

  for (const TrainTarget& t : targets) {
    tick("preparing target " + t.label);
    if (!t.character.has_mesh())
      throw Error(t.character.source_path, "training target " + t.label + " has no mesh");
    PreparedTarget p;
    p.label = t.label;
    p.character = &t.character;
    p.rig = build_canon_rig(t.character, map_humanoid(t.character.skeleton));
    p.index = std::make_unique<CorrespondenceIndex>(p.rig);
    p.collisions = std::make_unique<EnergyCollisions>(t.character, p.rig);
    if (needs_table(weights)) {
      GeodesicTableOptions go;
      go.landmarks = 256;
      p.geodesic = std::make_shared<GeodesicTable>(t.character.mesh, go);
    }
    p.points = point_features(p.rig);
    targets_.push_back(std::move(p));
  }
  if (targets_.empty()) throw Error("training: no target character");
  report_progress(progress, 1.0, "training set ready");
}

int TrainingSet::frames() const {
  int n = 0;
  for (const auto& m : motions_)
    n += int(m.poses.size());
  return n;
}

int TrainingSet::contact_frames() const {
  int n = 0;
  for (const auto& m : motions_)
    n += m.contact_frames;
  return n;
}

std::pair<int, int> TrainingSet::draw(std::mt19937_64& rng, int frames,
                                      double contact_windows) const {
  if (contact_windows > 0 && !contact_frame_list_.empty() &&
      std::uniform_real_distribution<double>(0, 1)(rng) < contact_windows) {
    int m = const_cast<std::discrete_distribution<int>&>(pick_contact_)(rng);
    const std::vector<int>& cf = contact_frame_list_[m];
    const int n = int(motions_[m].poses.size());
    const int c = cf[std::uniform_int_distribution<size_t>(0, cf.size() - 1)(rng)];
    if (n < frames) return {m, c}; // played forth and back: the window starts on the contact
    // Starts whose window holds frame c (lo <= hi since c < n).
    const int lo = std::max(0, c - frames + 1), hi = std::min(c, n - frames);
    return {m, std::uniform_int_distribution<int>(lo, hi)(rng)};
  }
  int m = const_cast<std::discrete_distribution<int>&>(pick_)(rng);
  int n = int(motions_[m].poses.size());
  int span = n >= frames ? n - frames + 1 : 2 * (n - 1);
  int start = int(std::uniform_int_distribution<int>(0, std::max(0, span - 1))(rng));
  return {m, start};
}

Window TrainingSet::window(int motion, int start, int frames, int target) {
  const PreparedMotion& m = motions_.at(motion);
  PreparedTarget& t = targets_.at(target);
  const int n = int(m.poses.size());
  Window w;
  w.motion = motion;
  w.target = target;
  std::vector<int> idx(frames);
  for (int i = 0; i < frames; ++i) {
    int k = start + i;
    if (n >= start + frames) {
      idx[i] = k;
    } else {
      int period = std::max(1, 2 * (n - 1));
      k %= period;
      idx[i] = k < n ? k : period - k;
    }
  }
  for (int i : idx)
    w.source.push_back(m.poses[i]);
  w.frames = source_frames(m.rig, t.rig, w.source);
  w.contacts.resize(frames);
  w.feet.resize(frames);
  for (int i = 0; i < frames; ++i) {
    w.feet[i] = m.feet[idx[i]];
    for (auto [a, b] : m.contacts[idx[i]]) {
      auto map = [&](uint32_t v) {
        uint64_t key = (uint64_t(motion) << 32) | v;
        auto it = t.correspondence.find(key);
        if (it != t.correspondence.end()) return it->second;
        uint32_t r = t.index->nearest(m.contact_features.at(v));
        t.correspondence.emplace(key, r);
        return r;
      };
      w.contacts[i].emplace_back(map(a), map(b));
    }
  }
  return w;
}

void TrainingSet::feature_statistics(std::vector<float>& mean, std::vector<float>& stddev) const {
  std::vector<double> s(kSourceFeatures, 0.0), s2(kSourceFeatures, 0.0);
  double count = 0;
  for (const auto& m : motions_) {
    std::vector<float> f = source_features(m.rig, m.poses, m.fps);
    for (size_t t = 0; t < m.poses.size(); ++t)
      for (int c = 0; c < kSourceFeatures; ++c) {
        double v = f[t * kSourceFeatures + c];
        s[c] += v;
        s2[c] += v * v;
      }
    count += double(m.poses.size());
  }
  mean.assign(kSourceFeatures, 0.0f);
  stddev.assign(kSourceFeatures, 1.0f);
  for (int c = 0; c < kSourceFeatures; ++c) {
    double mu = s[c] / count;
    double var = std::max(0.0, s2[c] / count - mu * mu);
    mean[c] = float(mu);
    stddev[c] = float(std::max(0.01, std::sqrt(var)));
  }
}

} // namespace tactile::net
