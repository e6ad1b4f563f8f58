#include "retarget/pipeline/retargeter.h"

#include "retarget/metrics/penetration_pairs.h"

#include "engine/core/error.h"
#include "engine/geometry/geodesic.h"
#include "engine/humanoid/humanoid.h"
#include "retarget/canon/foot_ik.h"
#include "retarget/canon/scale_animation.h"
#include "retarget/contacts/correspondence.h"
#include "retarget/contacts/reach_gate.h"
#include "retarget/metrics/penetration_pairs.h"
#include "retarget/pipeline/method_runner.h"
#include "retarget/pipeline/solve_scale.h"

#include <chrono>
#include <cstdio>
#include <optional>

namespace tactile {

struct Retargeter::Impl {
  const Character& source;
  const Character& target;
  Motion motion;
  CanonRig source_rig, target_rig;
  ContactAnalysis contacts;
  std::vector<uint32_t> correspondence;
  std::vector<std::vector<TargetPair>> target_pairs; // the enforced ones (reach.pairs)
  ReachGateResult reach;                             // what the metrics measure too
  std::vector<CanonPose> source_poses, copy_poses;
  std::vector<std::string> warnings;
  std::unique_ptr<CollisionDetector> detector; // target, all pairs, for the overlay
  std::unique_ptr<MethodRunner> runner;        // caches the optimiser / network across runs
  // The methods' target (solve_scale.h): the target itself, or a copy scaled by `scale` when
  // its height is far from any body size; the copy poses likewise.
  float scale = 1.0f;
  Character scaled_target;
  CanonRig scaled_rig;
  std::vector<CanonPose> scaled_copy;
  const Character& solve_target() const { return scale == 1.0f ? target : scaled_target; }
  const CanonRig& solve_rig() const { return scale == 1.0f ? target_rig : scaled_rig; }
  const std::vector<CanonPose>& solve_copy() const {
    return scale == 1.0f ? copy_poses : scaled_copy;
  }

  Impl(const Character& s, const Character& t) : source(s), target(t) {}
};

Retargeter::Retargeter(const Character& source, const Motion& motion, const Character& target,
                       const ProgressFn& progress)
    : impl_(std::make_unique<Impl>(source, target)) {
  Impl& I = *impl_;
  motion.validate(source.skeleton);
  I.motion = read_without_collapsed_scales(source.skeleton, motion, source.source_path, I.warnings);
  const Motion& clip = I.motion;
  report_progress(progress, 0.0, "mapping skeletons");
  source.require_usable_mesh();
  target.require_usable_mesh();
  HumanoidMap smap = map_character(source);
  HumanoidMap tmap = map_character(target);
  I.source_rig = build_source_rig(source, smap, clip);
  I.target_rig = build_canon_rig(target, tmap);
  I.source_poses = canon_poses_from_motion(source.skeleton, I.source_rig, clip);
  I.copy_poses = copy_canon_poses(I.source_rig, I.target_rig, I.source_poses);
  if (!target.has_mesh())
    I.warnings.push_back(target.source_path +
                         ": target has no mesh: contacts and penetration are not modelled");

  auto sub = [&](double a, double b) -> ProgressFn {
    if (!progress) return {};
    return
        [&progress, a, b](double f, const std::string& s) { return progress(a + (b - a) * f, s); };
  };
  if (source.has_mesh()) {
    I.contacts = naming_file(source.source_path, [&] {
      return analyze_contacts(source, I.source_rig, clip, {}, sub(0.05, 0.75));
    });
    if (target.has_mesh()) {
      report_progress(progress, 0.75, "vertex correspondence");
      I.correspondence = compute_correspondence(I.source_rig, I.target_rig, {}, sub(0.75, 0.95));
      // Contacts out of reach for the target's proportions are not enforced (reach_gate.h).
      I.reach = reachable_target_pairs(I.contacts, I.correspondence, I.target_rig, I.copy_poses, {},
                                       {&I.source_rig, &I.source_poses});
      I.target_pairs = I.reach.pairs;
      for (std::string& w : describe_reach_gate(I.reach, target.source_path, I.target_rig.height))
        I.warnings.push_back(std::move(w));
    }
  } else {
    // Foot contacts come from the skeleton alone; self-contacts need the source's mesh.
    I.contacts = analyze_foot_contacts(source, I.source_rig, clip);
    I.warnings.push_back(source.source_path +
                         ": source has no mesh: self-contacts cannot be detected (use "
                         "`tactile make-character --skeleton` to build a body for it)");
  }
  if (I.target_pairs.size() != size_t(clip.frames)) I.target_pairs.assign(clip.frames, {});
  if (target.has_mesh())
    I.detector = naming_file(target.source_path,
                             [&] { return overlay_detector(target.mesh, I.target_rig); });
  I.scale = solve_scale(I.target_rig.height);
  if (I.scale != 1.0f) {
    I.scaled_target = scaled_character(target, I.scale);
    I.scaled_rig = build_canon_rig(I.scaled_target, tmap);
    I.scaled_copy = I.copy_poses;
    scale_hips(I.scaled_copy, I.scale);
    char what[200];
    std::snprintf(what, sizeof what,
                  ": the character is %.4g m tall (outside %.1f-%.0f m: other units than metres?), "
                  "so the methods solve it scaled to %.1f m; the output keeps the file's units",
                  double(I.target_rig.height), double(kSolveHeightMin), double(kSolveHeightMax),
                  double(kSolveHeight));
    I.warnings.push_back(target.source_path + what);
  }
  I.runner = std::make_unique<MethodRunner>(source, I.solve_target(), I.source_rig, I.solve_rig());
  report_progress(progress, 1.0, "ready");
}

Retargeter::~Retargeter() = default;

std::unique_ptr<CollisionDetector> overlay_detector(const Mesh& mesh, const CanonRig& rig) {
  PenetrationEnergy::PairRule rule = motion_penetration_rule(rig, mesh.positions, mesh.triangles);
  auto d = std::make_unique<CollisionDetector>(mesh.positions, mesh.triangles,
                                               std::move(rule.triangle_groups), rule.filter);
  d->update(mesh.positions);
  d->set_excluded_pairs(d->intersecting());
  return d;
}

std::vector<TrianglePair> penetrating_pairs(CollisionDetector& detector,
                                            const std::vector<Vec3>& positions) {
  detector.update(positions);
  return detector.intersecting();
}

RetargetResult Retargeter::run(const RetargetSettings& settings, const ProgressFn& progress,
                               const RunOptions& options) {
  validate(settings);
  Impl& I = *impl_;
  RetargetResult r;
  r.settings = settings;
  r.warnings = I.warnings;
  const int n = I.motion.frames;
  const int last = options.last < 0 ? n : std::min(options.last, n);
  const int first = std::clamp(options.first, 0, last);

  auto t0 = std::chrono::steady_clock::now();
  MethodInputs in{I.source_poses, I.solve_copy(), I.contacts, I.target_pairs, last};
  I.runner->set_fused_energy(options.fused_energy);
  std::vector<CanonPose> poses = I.runner->run(settings, in, [&](double f, const std::string& s) {
    return !progress || progress(0.8 * f, s);
  });
  if (I.scale != 1.0f) scale_hips(poses, 1.0f / I.scale);
  double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  poses.erase(poses.begin(), poses.begin() + first);
  r.poses = std::move(poses);
  r.seconds = secs;
  r.frames_per_second = secs > 0 ? last / secs : 0;

  Motion out = motion_from_canon(I.target.skeleton, I.target_rig, r.poses, I.motion.fps,
                                 I.motion.name.empty() ? std::string("retargeted") : I.motion.name);

  if (options.penetrating && I.detector) {
    report_progress(progress, 0.8, "penetration overlay");
    std::vector<Vec3> pos;
    r.penetrating.resize(r.poses.size());
    for (size_t f = 0; f < r.poses.size(); ++f) {
      canon_skin(I.target_rig, canon_fk(I.target_rig, r.poses[f]), pos);
      r.penetrating[f] = penetrating_pairs(*I.detector, pos);
    }
  }
  if (options.metrics && I.target.has_mesh() && first == 0 && last == n) {
    report_progress(progress, 0.85, "metrics");
    r.metrics = evaluate(out, options.reference, [&](double f, const std::string& s) {
      return !progress || progress(0.85 + 0.15 * f, s);
    });
    r.has_metrics = true;
  }
  if (settings.fps > 0 && std::abs(settings.fps - I.motion.fps) > 1e-6)
    out = resample(out, float(settings.fps));
  r.motion = std::move(out);
  report_progress(progress, 1.0, "done");
  return r;
}

Metrics Retargeter::evaluate(const Motion& result, const Motion* reference,
                             const ProgressFn& progress) const {
  const Impl& I = *impl_;
  if (!I.target.has_mesh()) throw Error(I.target.source_path, "metrics need a target mesh");
  MetricsCase mc;
  mc.source = &I.source;
  mc.source_rig = &I.source_rig;
  mc.source_motion = &I.motion;
  mc.target = &I.target;
  mc.target_rig = &I.target_rig;
  mc.result = &result;
  mc.contacts = &I.contacts;
  mc.correspondence = I.correspondence.empty() ? nullptr : &I.correspondence;
  mc.reach = I.correspondence.empty() ? nullptr : &I.reach;
  mc.reference = reference;
  return compute_metrics(mc, MetricsSettings{}, progress);
}

CanonPose Retargeter::solve_frame(const RetargetSettings& settings, int frame,
                                  const CanonPose* previous, const CanonPose& warm_start,
                                  std::span<const CanonPose> earlier) {
  validate(settings);
  Impl& I = *impl_;
  if (frame < 0 || frame >= I.motion.frames) throw Error("frame out of range");
  MethodInputs in{I.source_poses, I.solve_copy(), I.contacts, I.target_pairs, I.motion.frames};
  if (I.scale == 1.0f)
    return I.runner->solve_frame(settings, in, frame, previous, warm_start, earlier);
  // In the methods' scale and back (solve_scale.h).
  auto scaled = [&](const CanonPose& p) {
    CanonPose q = p;
    q.hips *= I.scale;
    return q;
  };
  std::optional<CanonPose> prev;
  if (previous) prev = scaled(*previous);
  std::vector<CanonPose> before(earlier.begin(), earlier.end());
  scale_hips(before, I.scale);
  CanonPose out = I.runner->solve_frame(settings, in, frame, prev ? &*prev : nullptr,
                                        scaled(warm_start), before);
  out.hips /= I.scale;
  return out;
}

const Character& Retargeter::source() const {
  return impl_->source;
}
const Character& Retargeter::target() const {
  return impl_->target;
}
const Motion& Retargeter::source_motion() const {
  return impl_->motion;
}
const CanonRig& Retargeter::source_rig() const {
  return impl_->source_rig;
}
const CanonRig& Retargeter::target_rig() const {
  return impl_->target_rig;
}
const ContactAnalysis& Retargeter::contacts() const {
  return impl_->contacts;
}
const std::vector<uint32_t>& Retargeter::correspondence() const {
  return impl_->correspondence;
}
const std::vector<std::vector<TargetPair>>& Retargeter::target_pairs() const {
  return impl_->target_pairs;
}
const std::vector<CanonPose>& Retargeter::source_poses() const {
  return impl_->source_poses;
}
const std::vector<CanonPose>& Retargeter::copy_poses() const {
  return impl_->copy_poses;
}
const std::vector<std::string>& Retargeter::warnings() const {
  return impl_->warnings;
}

} // namespace tactile
