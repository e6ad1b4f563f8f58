#include "retarget/pipeline/method_runner.h"

#include "engine/core/error.h"
#include "engine/geometry/geodesic.h"
#include "retarget/canon/foot_ik.h"
#include "retarget/torch/frame_optimizer.h"
#include "retarget/torch/network.h"

namespace tactile {

struct MethodRunner::Impl {
  const Character& source;
  const Character& target;
  const CanonRig& source_rig;
  const CanonRig& target_rig;
  std::unique_ptr<FrameOptimizer> optimizer;
  std::shared_ptr<const GeodesicTable> geodesic;
  std::vector<SourceFrame> source_frames_cache;
  std::unique_ptr<NetworkRetargeter> network;
  std::string network_path;
  bool fused_energy = true;
  bool network_fused = true; // fused_energy of the cached network

  const std::vector<SourceFrame>& frames(const MethodInputs& in) {
    if (source_frames_cache.size() != in.source_poses.size())
      source_frames_cache = source_frames(source_rig, target_rig, in.source_poses);
    return source_frames_cache;
  }

  FrameOptimizer& get_optimizer(const RetargetSettings& s) {
    if (!target.has_mesh()) throw Error(target.source_path, "optimize needs a target mesh");
    if (!geodesic && s.weights.geodesic && s.weights.geodesic_strength > 0)
      geodesic = std::make_shared<GeodesicTable>(target.mesh);
    FrameOptimizerOptions fo;
    fo.fused_energy = fused_energy;
    if (!optimizer) {
      optimizer = std::make_unique<FrameOptimizer>(target, target_rig, source_rig, s, fo, geodesic);
    } else {
      optimizer->set_settings(s);
      if (optimizer->options().fused_energy != fused_energy) {
        fo = optimizer->options();
        fo.fused_energy = fused_energy;
        optimizer->set_options(fo);
      }
    }
    return *optimizer;
  }

  NetworkRetargeter& get_network(const RetargetSettings& s) {
    if (!target.has_mesh())
      throw Error(target.source_path, "the network methods need a target mesh");
    const std::string path =
        s.network_weights.empty() ? default_network_weights() : s.network_weights;
    if (!network || network_path != path || network_fused != fused_energy) {
      // geodesic may be null: the network then builds its own table on the first ESO frame.
      EsoOptions eo;
      eo.fused_energy = fused_energy;
      eo.plain_steps = fused_energy;
      network =
          std::make_unique<NetworkRetargeter>(path, source_rig, target, target_rig, geodesic, eo);
      network_path = path;
      network_fused = fused_energy;
    }
    return *network;
  }

  FrameInputs inputs(const MethodInputs& in, int t, const CanonPose* previous) {
    FrameInputs fi;
    fi.source = frames(in)[t];
    for (const auto& p : in.target_pairs[t])
      fi.contacts.emplace_back(p.a, p.b);
    for (int j = 0; j < 4; ++j)
      fi.foot_contact[j] = in.contacts.feet.flags[t][j] != 0;
    fi.previous = previous;
    fi.foot_velocity_scale =
        foot_velocity_scale(float(in.contacts.fps), in.contacts.settings.feet.reference_fps);
    return fi;
  }
};

MethodRunner::MethodRunner(const Character& source, const Character& target,
                           const CanonRig& source_rig, const CanonRig& target_rig)
    : impl_(new Impl{source, target, source_rig, target_rig, nullptr, nullptr, {}, nullptr, {}}) {}

MethodRunner::~MethodRunner() = default;

void MethodRunner::set_fused_energy(bool on) {
  impl_->fused_energy = on;
}

std::vector<CanonPose> MethodRunner::run(const RetargetSettings& settings, const MethodInputs& in,
                                         const ProgressFn& progress) {
  Impl& I = *impl_;
  const int n = in.frames;
  std::vector<CanonPose> out(in.copy_poses.begin(), in.copy_poses.begin() + n);
  switch (settings.method) {
  case Method::Copy:
    break;
  case Method::CopyIk: {
    std::vector<CanonPose> src(in.source_poses.begin(), in.source_poses.begin() + n);
    san_foot_fix(I.source_rig, src, I.target_rig, out, float(in.contacts.fps));
    break;
  }
  case Method::Optimize: {
    FrameOptimizer& opt = I.get_optimizer(settings);
    const auto& sf = I.frames(in);
    FootAnchors anchors;
    for (int t = 0; t < n; ++t) {
      const CanonPose* prev = t > 0 ? &out[t - 1] : nullptr;
      CanonPose warm = t > 0 ? warm_start_from(out[t - 1], sf[t - 1], sf[t]) : in.copy_poses[0];
      FrameInputs fi = I.inputs(in, t, prev);
      anchors.apply(fi, settings.weights.foot_anchor);
      out[t] = opt.solve(fi, warm);
      anchors.update(I.target_rig, fi, out[t]);
      if ((t & 3) == 0) report_progress(progress, double(t + 1) / n, "optimize");
    }
    break;
  }
  case Method::Network:
  case Method::NetworkEso:
  case Method::NetworkIk: {
    NetworkRetargeter& net = I.get_network(settings);
    std::vector<FrameInputs> fi(static_cast<size_t>(n));
    for (int t = 0; t < n; ++t)
      fi[size_t(t)] = I.inputs(in, t, nullptr); // the network keeps its own previous output
    std::vector<CanonPose> src(in.source_poses.begin(), in.source_poses.begin() + n);
    out = net.run(src, fi, float(in.contacts.fps), settings, progress);
    break;
  }
  }
  report_progress(progress, 1.0, method_name(settings.method));
  return out;
}

CanonPose MethodRunner::solve_frame(const RetargetSettings& settings, const MethodInputs& in, int t,
                                    const CanonPose* previous, const CanonPose& warm,
                                    std::span<const CanonPose> earlier) {
  Impl& I = *impl_;
  switch (settings.method) {
  case Method::Copy:
    return in.copy_poses[t];
  case Method::Optimize: {
    // The feet's anchors from the frames before (as the run sets them).
    FootAnchors anchors;
    for (int f = 0; f < t && f < int(earlier.size()); ++f)
      anchors.update(I.target_rig, I.inputs(in, f, nullptr), earlier[size_t(f)]);
    FrameInputs fi = I.inputs(in, t, previous);
    anchors.apply(fi, settings.weights.foot_anchor && int(earlier.size()) >= t);
    return I.get_optimizer(settings).solve(fi, warm);
  }
  default: {
    // Whole-clip methods (foot IK needs the runs around t): run up to t and take frame t.
    MethodInputs upto{in.source_poses, in.copy_poses, in.contacts, in.target_pairs,
                      std::min(in.frames, t + 6)};
    return run(settings, upto, {})[t];
  }
  }
}

} // namespace tactile
