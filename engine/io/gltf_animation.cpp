// Animation reading of the glTF reader: every clip is sampled at a detected frame rate into a
// Motion on the skeleton. Frame f of a clip is at time t0 + f / fps, t0 = the clip's first key
// time (usually 0). Channels are sampled independently (own key times, own interpolation:
// LINEAR with slerp for rotations, STEP, CUBICSPLINE with Hermite tangents) and clamp outside
// their key range; properties no channel animates keep the node's own TRS (glTF semantics: the
// node pose, which may differ from the reference pose in Skeleton::rest).
#include "engine/core/error.h"
#include "engine/io/gltf_internal.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>

namespace tactile::gltf {

namespace {

enum class Path { Translation, Rotation, Scale };
enum class Interp { Linear, Step, Cubic };

struct Track {
  int joint = 0;
  Path path = Path::Translation;
  Interp interp = Interp::Linear;
  int comps = 3;
  std::vector<double> times;
  std::vector<double> values;
};

// Rates a clip's keys are recognised at (detect_fps), and the rates sparse keys are sampled at.
constexpr float kCommonRates[] = {10, 12, 15, 20, 24, 25, 30, 48, 50, 60, 90, 100, 120};
constexpr float kSamplingRates[] = {24, 25, 30, 50, 60, 120};

/// Value number `k` of element kind `slot` (0 in-tangent, 1 value, 2 out-tangent for cubic).
Eigen::Vector4d element(const Track& t, size_t k, int slot) {
  size_t e = t.interp == Interp::Cubic ? 3 * k + size_t(slot) : k;
  Eigen::Vector4d v = Eigen::Vector4d::Zero();
  for (int c = 0; c < t.comps; ++c)
    v[c] = t.values[e * t.comps + c];
  return v;
}

Eigen::Vector4d sample(const Track& t, double time) {
  const auto& ts = t.times;
  if (time <= ts.front()) return element(t, 0, 1);
  if (time >= ts.back()) return element(t, ts.size() - 1, 1);
  size_t k1 = size_t(std::upper_bound(ts.begin(), ts.end(), time) - ts.begin());
  size_t k0 = k1 - 1;
  const double dt = ts[k1] - ts[k0];
  if (t.interp == Interp::Step || !(dt > 0)) return element(t, dt > 0 ? k0 : k1, 1);
  const double u = (time - ts[k0]) / dt;
  Eigen::Vector4d a = element(t, k0, 1), b = element(t, k1, 1);
  if (t.interp == Interp::Cubic) {
    const double u2 = u * u, u3 = u2 * u;
    Eigen::Vector4d out = element(t, k0, 2), in = element(t, k1, 0);
    Eigen::Vector4d p = (2 * u3 - 3 * u2 + 1) * a + dt * (u3 - 2 * u2 + u) * out +
                        (-2 * u3 + 3 * u2) * b + dt * (u3 - u2) * in;
    if (t.path == Path::Rotation) p.normalize();
    return p;
  }
  if (t.path == Path::Rotation) {
    Eigen::Quaterniond qa(a[3], a[0], a[1], a[2]), qb(b[3], b[0], b[1], b[2]);
    Eigen::Quaterniond q = qa.normalized().slerp(u, qb.normalized()).normalized();
    return Eigen::Vector4d(q.x(), q.y(), q.z(), q.w());
  }
  return (1 - u) * a + u * b;
}

} // namespace

float detect_fps(const std::vector<double>& key_times, bool curves) {
  if (key_times.empty()) return 30.0f;
  const auto [lo, hi] = std::minmax_element(key_times.begin(), key_times.end());
  if (*hi - *lo < 1e-6) return 30.0f; // a single pose: no spacing to detect
  auto on_grid = [&](float r) {
    for (double t : key_times) {
      double f = t * r;
      if (std::abs(f - std::round(f)) > 0.02) return false;
    }
    return true;
  };
  std::vector<double> ts = key_times;
  std::sort(ts.begin(), ts.end());
  std::vector<double> dts;
  for (size_t i = 1; i < ts.size(); ++i)
    if (ts[i] - ts[i - 1] > 1e-6) dts.push_back(ts[i] - ts[i - 1]);
  if (dts.empty()) return 30.0f;
  std::nth_element(dts.begin(), dts.begin() + dts.size() / 2, dts.end());
  const double raw = 1.0 / dts[dts.size() / 2];
  // Keys baked at a rate (every frame keyed, as exporters and our writer do): that rate, even a
  // low one (a clip written at 15 fps lies on the 30 fps grid too, and read at 30 it doubled its
  // frame count).
  for (float r : kCommonRates)
    if (std::abs(raw - r) <= 0.03 * r && on_grid(r) && !(curves && r < 24)) return r;
  // Sparse keys (an animator's keys seconds apart) or off any grid: sampled at the first
  // film/video rate whose grid holds them, else near the spacing, else 30.
  for (float r : kSamplingRates)
    if (on_grid(r)) return r;
  for (float r : kSamplingRates)
    if (std::abs(raw - r) <= 0.03 * r) return r;
  return raw > 120 ? 120.0f : 30.0f;
}

std::vector<Motion> read_animations(const Context& ctx, const NodeGraph& graph,
                                    const std::vector<int>& joint_nodes) {
  const auto& m = *ctx.model;
  std::vector<int> node_joint(m.nodes.size(), -1);
  for (size_t j = 0; j < joint_nodes.size(); ++j)
    node_joint[joint_nodes[j]] = int(j);
  const int nj = int(joint_nodes.size());
  std::vector<Motion> clips;

  for (size_t ai = 0; ai < m.animations.size(); ++ai) {
    const auto& anim = m.animations[ai];
    const std::string name = anim.name.empty() ? "clip " + std::to_string(ai) : anim.name;
    const std::string what_clip = "animation '" + name + "'";
    std::vector<Track> tracks;
    int outside = 0, morph = 0;
    for (size_t ci = 0; ci < anim.channels.size(); ++ci) {
      const auto& ch = anim.channels[ci];
      if (ch.target_path == "weights") { // morph target weights: not part of a Motion
        ++morph;
        continue;
      }
      if (ch.target_node < 0 || size_t(ch.target_node) >= m.nodes.size()) {
        ctx.warn(what_clip + " channel " + std::to_string(ci) +
                 " has no valid target node; ignored");
        continue;
      }
      Track t;
      if (ch.target_path == "translation")
        t.path = Path::Translation;
      else if (ch.target_path == "rotation")
        t.path = Path::Rotation;
      else if (ch.target_path == "scale")
        t.path = Path::Scale;
      else {
        ctx.warn(what_clip + " channel " + std::to_string(ci) + " animates '" + ch.target_path +
                 "'; ignored");
        continue;
      }
      t.joint = node_joint[ch.target_node];
      if (t.joint < 0) {
        ++outside;
        continue;
      }
      const std::string what = what_clip + " channel " + std::to_string(ci) + " (" +
                               ch.target_path + " of node '" + graph.names[ch.target_node] + "')";
      if (ch.sampler < 0 || size_t(ch.sampler) >= anim.samplers.size())
        ctx.fail(what + " names sampler " + std::to_string(ch.sampler) + ", which does not exist");
      const auto& s = anim.samplers[ch.sampler];
      if (s.interpolation == "STEP")
        t.interp = Interp::Step;
      else if (s.interpolation == "CUBICSPLINE")
        t.interp = Interp::Cubic;
      else if (s.interpolation.empty() || s.interpolation == "LINEAR")
        t.interp = Interp::Linear;
      else
        ctx.fail(what + " has an unknown interpolation '" + s.interpolation + "'");
      t.times = read_accessor(ctx, s.input, 1, "key times of " + what);
      if (t.times.empty()) ctx.fail(what + " has no keyframes (zero-frame animation)");
      for (size_t k = 1; k < t.times.size(); ++k)
        if (t.times[k] < t.times[k - 1])
          ctx.fail("key times of " + what + " decrease at key " + std::to_string(k));
      t.comps = t.path == Path::Rotation ? 4 : 3;
      t.values = read_accessor(ctx, s.output, t.comps, "key values of " + what);
      const size_t expect = t.times.size() * (t.interp == Interp::Cubic ? 3 : 1);
      if (t.values.size() != expect * t.comps)
        ctx.fail(what + " has " + std::to_string(t.values.size() / t.comps) + " key values for " +
                 std::to_string(t.times.size()) + " key times");
      if (t.path == Path::Rotation)
        for (size_t k = 0; k < t.times.size(); ++k)
          if (!(element(t, k, 1).norm() > 1e-12))
            ctx.fail(what + " has a zero-length quaternion at key " + std::to_string(k));
      tracks.push_back(std::move(t));
    }
    if (outside > 0)
      ctx.warn(what_clip + ": " + std::to_string(outside) +
               " channel(s) animate nodes outside the skeleton; ignored");
    if (morph > 0)
      ctx.warn(what_clip + ": " + std::to_string(morph) +
               " channel(s) animate morph target weights, which are not read");
    if (tracks.empty()) {
      ctx.warn(what_clip + " animates no skeleton node; skipped");
      continue;
    }

    std::vector<double> all_times;
    double t0 = tracks[0].times.front(), t1 = tracks[0].times.back();
    for (const auto& t : tracks) {
      t0 = std::min(t0, t.times.front());
      t1 = std::max(t1, t.times.back());
      all_times.insert(all_times.end(), t.times.begin(), t.times.end());
    }
    if (t1 - t0 < 1e-6 && all_times.size() > tracks.size())
      ctx.warn(what_clip + " has several keys but all at one time (" + std::to_string(t0) +
               " s): read as a single pose");
    const bool curves = std::any_of(tracks.begin(), tracks.end(),
                                    [](const Track& t) { return t.interp == Interp::Cubic; });
    const float fps = detect_fps(all_times, curves);
    const double span = (t1 - t0) * fps;
    if (!(span < 1e6) || span * nj > 5e7)
      ctx.fail(what_clip + " lasts " + std::to_string(t1 - t0) + " s; too long to sample");
    const int frames = int(std::lround(span)) + 1;

    Motion mo;
    mo.name = name;
    mo.fps = fps;
    mo.frames = frames;
    mo.joints = nj;
    mo.rotations.resize(size_t(frames) * nj);
    mo.translations.resize(size_t(frames) * nj);
    std::vector<Vec3> scales(size_t(frames) * nj);
    for (int f = 0; f < frames; ++f)
      for (int j = 0; j < nj; ++j) {
        const Transform& trs = graph.trs[joint_nodes[j]];
        mo.rotation(f, j) = trs.rotation;
        mo.translation(f, j) = trs.translation;
        scales[size_t(f) * nj + j] = trs.scale;
      }
    for (const auto& t : tracks)
      for (int f = 0; f < frames; ++f) {
        Eigen::Vector4d v = sample(t, t0 + double(f) / fps);
        size_t i = size_t(f) * nj + t.joint;
        if (t.path == Path::Rotation)
          mo.rotations[i] = Quat(float(v[3]), float(v[0]), float(v[1]), float(v[2])).normalized();
        else if (t.path == Path::Translation)
          mo.translations[i] = v.head<3>().cast<float>();
        else
          scales[i] = v.head<3>().cast<float>();
      }
    bool scaled = false;
    for (const auto& s : scales)
      scaled |= (s - Vec3::Ones()).cwiseAbs().maxCoeff() > 1e-6f;
    if (scaled) mo.scales = std::move(scales);
    clips.push_back(std::move(mo));
  }
  return clips;
}

} // namespace tactile::gltf
