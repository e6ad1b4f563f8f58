#include "retarget/metrics/metrics.h"

#include "engine/core/error.h"
#include "engine/core/kinematics.h"
#include "engine/humanoid/humanoid.h"
#include "retarget/metrics/penetration_pairs.h"
#include "retarget/metrics/penetration_rate.h"
#include "retarget/penetration/cone_field.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace tactile {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double mean(const std::vector<double>& v) {
  double s = 0;
  int n = 0;
  for (double x : v)
    if (!std::isnan(x)) {
      s += x;
      ++n;
    }
  return n ? s / n : kNaN;
}

// Stage fractions of the progress bar.
struct Stages {
  const ProgressFn& fn;
  double begin = 0, end = 1;
  ProgressFn sub(double b, double e) const {
    if (!fn) return {};
    return [this, b, e](double f, const std::string& s) { return fn(b + (e - b) * f, s); };
  }
};

} // namespace

Metrics compute_metrics(const MetricsCase& in, const MetricsSettings& settings,
                        const ProgressFn& progress) {
  if (!in.source || !in.source_rig || !in.source_motion || !in.target || !in.target_rig ||
      !in.result)
    throw Error("metrics: source, source rig, source motion, target, target rig and result "
                "are all required");
  const Character& src = *in.source;
  const Character& tgt = *in.target;
  if (!tgt.has_mesh()) throw Error(tgt.source_path, "target needs a mesh");
  in.source_motion->validate(src.skeleton);
  in.result->validate(tgt.skeleton);
  Stages stages{progress};

  // Frames: result at the source rate.
  const Motion& sm = *in.source_motion;
  Motion resampled;
  const Motion* rm = in.result;
  if (std::abs(rm->fps - sm.fps) > 1e-3f * sm.fps) {
    resampled = resample(*rm, sm.fps);
    rm = &resampled;
  }
  if (std::abs(rm->frames - sm.frames) > 1)
    throw Error("metrics: the result has " + std::to_string(rm->frames) + " frames at " +
                std::to_string(sm.fps) + " fps, the source motion " + std::to_string(sm.frames) +
                ": they are not the same clip");
  const int n = std::min(rm->frames, sm.frames);

  // Source contacts and the correspondence.
  ContactAnalysis own_contacts;
  const ContactAnalysis* contacts = in.contacts;
  if (!contacts) {
    // A source without a mesh has no self-contacts to measure (contact_error NaN).
    own_contacts =
        src.has_mesh()
            ? analyze_contacts(src, *in.source_rig, sm, settings.contacts, stages.sub(0.0, 0.4))
            : analyze_foot_contacts(src, *in.source_rig, sm, settings.contacts);
    contacts = &own_contacts;
  }
  if (contacts->frames() < n || contacts->feet.frames() < n)
    throw Error("metrics: the given contacts cover " + std::to_string(contacts->frames()) +
                " frames, the motion " + std::to_string(n));
  std::vector<uint32_t> own_corr;
  const std::vector<uint32_t>* corr = in.correspondence;
  if (!corr && contacts->frames_with_contacts() > 0) {
    if (!src.has_mesh()) throw Error(src.source_path, "source needs a mesh");
    own_corr = compute_correspondence(*in.source_rig, *in.target_rig, settings.correspondence,
                                      stages.sub(0.4, 0.45));
    corr = &own_corr;
  }

  // The copy motion: the position error's reference without a ground truth, and the pose that
  // judges which contacts are out of reach (reach_gate.h), as retargeting does.
  std::vector<CanonPose> source_poses, copy;
  auto copy_poses = [&]() -> const std::vector<CanonPose>& {
    if (copy.empty()) {
      source_poses = canon_poses_from_motion(src.skeleton, *in.source_rig, sm);
      copy = copy_canon_poses(*in.source_rig, *in.target_rig, source_poses);
    }
    return copy;
  };
  // The target pairs of every contact, out-of-reach ones slid as retargeting slides them.
  ReachGateResult own_gate;
  const ReachGateResult* gate = in.reach;
  if (!gate && corr) {
    const auto& cp = copy_poses();
    own_gate = reachable_target_pairs(*contacts, *corr, *in.target_rig, cp, {},
                                      {in.source_rig, &source_poses});
    gate = &own_gate;
  }
  static const std::vector<std::vector<TargetPair>> kNoPairs;
  const auto& measured = gate ? gate->measured : kNoPairs;
  std::vector<std::string> contact_notes;
  if (gate) contact_notes = describe_reach_gate(*gate, tgt.source_path, in.target_rig->height);

  Metrics out;
  out.frames = n;
  out.contact_notes = std::move(contact_notes);
  const float h = in.target_rig->height > 0 ? in.target_rig->height : tgt.height();
  if (!(h > 0)) throw Error(tgt.source_path, "target has no height");

  // Foot contacts of the result against the source's.
  FootContacts feet =
      detect_foot_contacts(tgt.skeleton, *in.target_rig, *rm, settings.contacts.feet);
  out.foot_accuracy_per_frame.resize(n);
  out.source_feet.assign(contacts->feet.flags.begin(), contacts->feet.flags.begin() + n);
  out.result_feet.assign(feet.flags.begin(), feet.flags.begin() + n);
  for (int f = 0; f < n; ++f) {
    int agree = 0;
    for (int j = 0; j < kFootJoints; ++j) {
      const bool same = (feet.flags[f][j] != 0) == (contacts->feet.flags[f][j] != 0);
      agree += same ? 1 : 0;
      out.foot_accuracy_per_joint[size_t(j)] += same ? 1.0 / n : 0.0;
    }
    out.foot_accuracy_per_frame[f] = agree / double(kFootJoints);
  }

  // Position error against the ground truth when given, else against the copy motion.
  {
    std::vector<CanonPose> ref;
    if (in.reference) {
      const Motion* gt = in.reference;
      Motion gt_resampled;
      if (gt->joints != int(tgt.skeleton.size()))
        throw Error("metrics: the reference motion has " + std::to_string(gt->joints) +
                    " joints, the target skeleton " + std::to_string(tgt.skeleton.size()));
      if (std::abs(gt->fps - sm.fps) > 1e-3f) {
        gt_resampled = resample(*gt, sm.fps);
        gt = &gt_resampled;
      }
      if (gt->frames < n)
        throw Error("metrics: the reference motion has " + std::to_string(gt->frames) +
                    " frames, the source motion " + std::to_string(n) +
                    ": they are not the same clip");
      ref = canon_poses_from_motion(tgt.skeleton, *in.target_rig, *gt);
    } else {
      ref = copy_poses();
    }
    out.position_from_reference = in.reference != nullptr;
    const double hn = in.target_rig->nkn_height;
    if (!(hn > 0)) throw Error(tgt.source_path, "target has no NKN height (bone lengths 0)");
    out.position_error_per_frame.resize(n);
    out.position_distance_per_joint.fill(0.0);
    for (int f = 0; f < n; ++f) {
      CanonWorld a =
          canon_fk(*in.target_rig, canon_pose_from_motion(tgt.skeleton, *in.target_rig, *rm, f));
      CanonWorld b = canon_fk(*in.target_rig, ref[f]);
      double s = 0;
      int cnt = 0;
      for (int k = 0; k < kCanonCount; ++k) {
        if (!in.target_rig->present[k]) continue;
        const double d2 = double((a.pos[k] - b.pos[k]).squaredNorm());
        s += d2 / hn;
        out.position_distance_per_joint[k] += std::sqrt(d2) / std::max(n, 1);
        ++cnt;
      }
      out.position_error_per_frame[f] = cnt ? s / cnt : 0.0;
    }
    for (int k = 0; k < kCanonCount; ++k)
      if (!in.target_rig->present[k])
        out.position_distance_per_joint[k] = std::numeric_limits<double>::quiet_NaN();
  }

  // Geometry: penetration (normalised mesh), contact distances, penetration rate.
  Mesh normalized = tgt.mesh;
  for (auto& p : normalized.positions)
    p /= h;
  PenetrationEnergy::Settings ps;
  ps.sigma = settings.sigma;
  ps.weighting.geodesic = settings.geodesic;
  ps.weighting.strength = settings.geodesic_strength;
  ps.geodesic.landmarks = settings.geodesic_landmarks;
  PenetrationEnergy::PairRule rule =
      motion_penetration_rule(*in.target_rig, normalized.positions, normalized.triangles,
                              settings.skip_adjacent_hops, settings.ignore_rest_intersections);
  const std::vector<int> part_of = rule.triangle_groups;
  PenetrationEnergy energy(normalized, ps, std::move(rule), stages.sub(0.45, 0.55));
  std::vector<double> by_parts(size_t(kCanonCount + 1) * (kCanonCount + 1), 0.0);
  PenetrationRate rate(tgt, *in.target_rig, settings.rate_margin,
                       settings.ignore_rest_intersections);

  out.penetration_per_frame.resize(n);
  out.penetration_rate_per_frame.resize(n);
  out.contact_error_per_frame.assign(n, kNaN);
  std::vector<double> squared(n, kNaN);
  std::vector<Vec3> pos, nrm;
  std::vector<float> flat;
  for (int f = 0; f < n; ++f) {
    report_progress(progress, 0.55 + 0.45 * f / n, "metrics");
    pose_mesh(tgt, *rm, f, pos, &nrm);
    flat.resize(pos.size() * 3);
    for (size_t v = 0; v < pos.size(); ++v)
      for (int d = 0; d < 3; ++d)
        flat[3 * v + d] = pos[v][d] / h;
    const PenetrationEnergy::Frame pf = energy.evaluate(flat.data());
    out.penetration_per_frame[f] = pf.energy;
    for (size_t p = 0; p < pf.pairs.size(); ++p) {
      const int a = part_of[pf.pairs[p].first], b = part_of[pf.pairs[p].second];
      by_parts[size_t(std::min(a, b)) * (kCanonCount + 1) + size_t(std::max(a, b))] +=
          pf.pair_energy[p];
    }
    out.penetration_rate_per_frame[f] = rate.rate(pos, nrm);
    if (!contacts->self[f].empty() && size_t(f) < measured.size()) {
      const auto& pairs = measured[f];
      double s = 0, s2 = 0;
      for (const auto& p : pairs) {
        if (p.a >= pos.size() || p.b >= pos.size())
          throw Error("metrics: the correspondence points outside the target mesh");
        double d = (pos[p.a] - pos[p.b]).norm() / h;
        s += d;
        s2 += d * d;
      }
      if (!pairs.empty()) {
        out.contact_error_per_frame[f] = s / pairs.size();
        squared[f] = s2 / pairs.size();
        ++out.contact_frames;
      }
    }
  }
  report_progress(progress, 1.0, "metrics");
  out.penetration = mean(out.penetration_per_frame);
  for (int a = 0; a <= kCanonCount; ++a)
    for (int b = a; b <= kCanonCount; ++b) {
      const double e = by_parts[size_t(a) * (kCanonCount + 1) + size_t(b)];
      if (e > 0 && n > 0) out.penetration_by_parts.push_back({a, b, e / n});
    }
  std::stable_sort(out.penetration_by_parts.begin(), out.penetration_by_parts.end(),
                   [](const PartPairPenetration& x, const PartPairPenetration& y) {
                     return x.penetration > y.penetration;
                   });
  out.penetration_rate = mean(out.penetration_rate_per_frame);
  out.contact_error = mean(out.contact_error_per_frame);
  out.contact_error_squared = mean(squared);
  out.foot_accuracy = mean(out.foot_accuracy_per_frame);
  out.position_error = mean(out.position_error_per_frame);
  if (n == 0) out.penetration = out.penetration_rate = out.foot_accuracy = out.position_error = 0;
  return out;
}

Metrics compute_metrics(const Character& source, const Motion& source_motion,
                        const Character& target, const Motion& result,
                        const MetricsSettings& settings, const ContactAnalysis* contacts,
                        const ProgressFn& progress) {
  HumanoidMap smap = map_character(source);
  HumanoidMap tmap = map_character(target);
  CanonRig srig = build_source_rig(source, smap, source_motion);
  CanonRig trig = build_canon_rig(target, tmap);
  MetricsCase in;
  in.source = &source;
  in.source_rig = &srig;
  in.source_motion = &source_motion;
  in.target = &target;
  in.target_rig = &trig;
  in.result = &result;
  in.contacts = contacts;
  return compute_metrics(in, settings, progress);
}

const char* penetration_part_name(int part) {
  if (part >= 0 && part < kCanonCount) return kCanonName[size_t(part)];
  return "static";
}

nlohmann::json metrics_to_json(const Metrics& m) {
  using nlohmann::json;
  auto num = [](double x) { return std::isnan(x) ? json(nullptr) : json(x); };
  auto arr = [&](const std::vector<double>& v) {
    json a = json::array();
    for (double x : v)
      a.push_back(num(x));
    return a;
  };
  json j;
  j["penetration"] = num(m.penetration);
  j["contact_error"] = num(m.contact_error);
  j["contact_error_squared"] = num(m.contact_error_squared);
  j["foot_accuracy"] = num(m.foot_accuracy);
  j["position_error"] = num(m.position_error);
  j["position_reference"] = m.position_from_reference ? "reference" : "copy";
  nlohmann::json per_joint = nlohmann::json::object();
  for (int k = 0; k < kCanonCount; ++k)
    per_joint[kCanonName[k]] = num(m.position_distance_per_joint[k]);
  j["position_distance_per_joint"] = per_joint;
  j["penetration_rate"] = num(m.penetration_rate);
  json parts = json::array();
  for (const PartPairPenetration& p : m.penetration_by_parts)
    parts.push_back({{"parts", {penetration_part_name(p.a), penetration_part_name(p.b)}},
                     {"penetration", p.penetration},
                     {"share", m.penetration > 0 ? p.penetration / m.penetration : 0.0}});
  j["penetration_by_parts"] = parts;
  nlohmann::json per_foot = nlohmann::json::object(), names = nlohmann::json::array();
  for (int k = 0; k < kFootJoints; ++k) {
    per_foot[foot_joint_name(k)] = num(m.foot_accuracy_per_joint[size_t(k)]);
    names.push_back(foot_joint_name(k));
  }
  j["foot_accuracy_per_joint"] = per_foot;
  auto flags = [](const std::vector<std::array<uint8_t, kFootJoints>>& v) {
    json a = json::array();
    for (const auto& f : v)
      a.push_back({int(f[0]), int(f[1]), int(f[2]), int(f[3])});
    return a;
  };
  j["foot_contacts"] = {
      {"joints", names}, {"source", flags(m.source_feet)}, {"result", flags(m.result_feet)}};
  j["frames"] = m.frames;
  j["contact_frames"] = m.contact_frames;
  j["per_frame"] = {{"penetration", arr(m.penetration_per_frame)},
                    {"contact_error", arr(m.contact_error_per_frame)},
                    {"foot_accuracy", arr(m.foot_accuracy_per_frame)},
                    {"position_error", arr(m.position_error_per_frame)},
                    {"penetration_rate", arr(m.penetration_rate_per_frame)}};
  return j;
}

} // namespace tactile
