// NetworkRetargeter: plain decoding and encoder-space optimisation (ESO, paper Eq. 10-11).
//
// Per frame t with ESO: z = h_enc(t) and a root-velocity correction d (metres per frame,
// starting at 0) are the variables; each of the N steps decodes frame t from the decoder state
// of frame t-1 with input z, runs canonical FK and skins the vertices the active terms need,
// evaluates E_full(t) (previous output frame fixed) and takes one step on z and d. Collision
// pairs are detected on the detached pose (full mesh) every EsoOptions::redetect_every steps and
// held fixed in between. The frame is then decoded from the final z, and that decode's decoder
// state carries on to t+1. A contact episode's first frames take more steps
// (EsoOptions::onset_step_factor).
#include "engine/core/error.h"
#include "engine/geometry/geodesic.h"
#include "retarget/canon/foot_ik.h"
#include "retarget/torch/active_set.h"
#include "retarget/torch/eso_kernel.h"
#include "retarget/torch/frame_energy.h"
#include "retarget/torch/network_collisions.h"
#include "retarget/torch/network_model.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>

namespace tactile {

using net::Tensor;

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

bool all_finite(const float* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

bool any_foot(const FrameInputs& in) {
  return std::any_of(in.foot_contact.begin(), in.foot_contact.end(), [](bool b) { return b; });
}

bool needs_table(const EnergyWeights& w) {
  return w.beta > 0 && w.geodesic && w.geodesic_strength > 0;
}

void check_options(const EsoOptions& o) {
  if (o.redetect_every < -1) throw Error("ESO redetect_every must be -1, 0 or positive");
  if (o.threads < 0) throw Error("ESO threads must not be negative");
}

} // namespace

struct NetworkRetargeter::Impl {
  net::LoadedNetwork loaded;
  net::RetargetNet model{nullptr};
  EsoOptions options;
  CanonRig source_rig, target_rig;
  energy::TorchRig rig;
  Mesh mesh;
  std::optional<net::EnergyCollisions> collisions;
  std::shared_ptr<const GeodesicTable> table;
  Tensor condition; // [1, C]
  net::EsoKernel kernel;
  EsoFrameStats stats;

  // Online state.
  bool started = false;
  float fps = 30;
  Tensor unit;                   // [1, 1] metres per frame of one velocity unit
  Tensor enc_state;              // [layers, 1, H_enc]
  std::vector<Tensor> dec_state; // decoder hidden after frame t-1
  Tensor previous;               // [1, kPreviousFeatures] normalised previous-output input
  Tensor prev_hips, prev_pos;    // [1, 3], [1, 22, 3] of frame t-1 (undefined at t = 0)
  CanonPose prev_source;
  FootAnchors anchors; // where the output's feet were planted (E_foot, EnergyWeights::foot_anchor)
  int frame = 0;
  bool was_holding = false; // frame t-1 had contact pairs to hold
  int onset_left = 0;       // frames of the current episode's onset still to boost

  // Scratch of the active set.
  energy::ActiveSetBuilder active_builder;
  std::vector<TrianglePair> found;
  std::vector<float> weights;
  std::vector<Vec3> posed; // the detached pose, every vertex

  Impl(const std::string& path, const CanonRig& srig, const Character& target, const CanonRig& trig,
       std::shared_ptr<const GeodesicTable> geo, const EsoOptions& o)
      : options(o), source_rig(srig), target_rig(trig), table(std::move(geo)) {
    check_options(options);
    net::set_torch_threads(options.threads);
    loaded = net::load_network(path.empty() ? default_network_weights() : path);
    model = loaded.net;
    if (!target.has_mesh())
      throw Error(target.source_path,
                  "the network needs a target mesh (its PointNet reads the vertices)");
    if (int(trig.skin_joint.size()) != target.mesh.vertex_count())
      throw Error(target.source_path, "canonical rig does not match the character's mesh");
    if (table && table->vertex_count() != target.mesh.vertex_count())
      throw Error(target.source_path, "geodesic table built on another mesh");
    rig = energy::TorchRig::build(trig);
    mesh = target.mesh;
    collisions.emplace(target, trig);
    active_builder = energy::ActiveSetBuilder(mesh.vertex_count(), mesh.triangles);
    torch::NoGradGuard ng;
    condition = net::target_condition(model, trig, net::point_tensor(trig)).unsqueeze(0);
    kernel = net::EsoKernel(model);
  }

  void reset(float f) {
    if (!(f > 0) || !std::isfinite(f)) throw Error("network: frame rate must be positive");
    fps = f;
    unit = torch::full({1, 1}, net::velocity_unit(target_rig, fps));
    enc_state = Tensor();
    dec_state = model->initial_decoder_state(1);
    previous = Tensor();
    prev_hips = prev_pos = Tensor();
    anchors.reset();
    frame = 0;
    was_holding = false;
    onset_left = 0;
    started = true;
  }

  Tensor source_feature(const CanonPose& src) {
    std::vector<CanonPose> two = {frame > 0 ? prev_source : src, src};
    std::vector<float> f = net::source_features(source_rig, two, fps);
    Tensor x = torch::from_blob(f.data() + net::kSourceFeatures, {1, 1, net::kSourceFeatures},
                                torch::kFloat32)
                   .clone();
    return model->normalize_source(x);
  }

  // Collision detection on the detached pose and the active vertex subset (as FrameOptimizer).
  energy::ActiveSet detect(const FrameInputs& in, const EnergyWeights& w, const Tensor& local,
                           const Tensor& hips) {
    torch::NoGradGuard ng;
    found.clear();
    if (w.beta > 0) {
      // The detached pose skinned by the plain sparse LBS (canon_rig.h): the dense torch
      // product of the energy's skinning costs ~20x more for every vertex.
      energy::CanonFk fk = energy::canon_fk(rig, local, hips);
      const Tensor rot = fk.rot.contiguous(), pos = fk.pos.contiguous();
      const float *r = rot.data_ptr<float>(), *p = pos.data_ptr<float>();
      CanonWorld world;
      for (int c = 0; c < kCanonCount; ++c) {
        world.rot[c] =
            Quat(Eigen::Map<const Eigen::Matrix<float, 3, 3, Eigen::RowMajor>>(r + 9 * c));
        world.pos[c] = Vec3(p[3 * c], p[3 * c + 1], p[3 * c + 2]);
      }
      canon_skin(target_rig, world, posed);
      static_assert(sizeof(Vec3) == 3 * sizeof(float), "positions are read as packed floats");
      if (!table && needs_table(w)) table = std::make_shared<GeodesicTable>(mesh);
      collisions->detect(reinterpret_cast<const float*>(posed.data()), w, table.get(), found,
                         weights);
    } else {
      weights.clear();
    }
    static const std::vector<std::pair<uint32_t, uint32_t>> no_contacts;
    energy::ActiveSet a = active_builder.build(rig, w.lambda > 0 ? in.contacts : no_contacts, found,
                                               weights, w.sigma);
    stats.colliding_pairs = int(found.size());
    stats.skinned_vertices = a.rows.size();
    return a;
  }

  Tensor energy_of(const energy::ActiveSet& a, const energy::FrameConstants& k,
                   const EnergyWeights& w, bool feet, const Tensor& local, const Tensor& hips,
                   const Tensor& o, const Tensor& pprev) {
    if (options.fused_energy)
      return energy::fused_frame_energy({rig, &a, k, w, feet, prev_hips, pprev}, local, o).sum();
    energy::CanonFk fk = energy::canon_fk(rig, local, hips);
    energy::Terms t;
    a.add_terms(rig, fk, t);
    if (feet && w.gamma > 0) t.foot = energy::e_foot(rig, fk.pos, pprev, k);
    if (w.rho > 0)
      t.weak_rotation = energy::e_weak_rotation(rig, local, k.reference_rot, w.torso_weight);
    t.weak_root = energy::e_weak_root(o, energy::weak_root_target(k, prev_hips, w.root_pull));
    if (w.omega > 0) t.ee = energy::e_ee(rig, fk.pos, pprev, k.ee_velocity);
    return energy::e_full(t, w).sum();
  }

  // A collision detection at ESO step n (timed apart from the forward pass). Returns false when
  // the frame takes no steps (EsoOptions::skip_inactive_frames: nothing active at step 0).
  bool redetect(int n, const FrameInputs& in, const EnergyWeights& w, const Tensor& local,
                const Tensor& hips, energy::ActiveSet& act, Clock::time_point t0) {
    Clock::time_point td = Clock::now();
    act = detect(in, w, local, hips);
    ++stats.detections;
    const double dt = seconds_since(td);
    stats.detect_seconds += dt;
    stats.forward_seconds -= dt;
    if (n == 0 && options.skip_inactive_frames && !act.has_contacts && !act.has_pen) {
      stats.skipped = true;
      stats.forward_seconds += seconds_since(t0);
      return false;
    }
    return true;
  }

  // ESO's N steps with the plain C++ kernel (EsoOptions::plain_steps): z (in: h_enc [1, H_enc],
  // out: the optimised code) and d (out: the root correction [1, 3]).
  void plain_eso(const FrameInputs& in, const RetargetSettings& s, const energy::FrameConstants& k,
                 Tensor& z_io, Tensor& d_out) {
    const EnergyWeights& w = s.weights;
    kernel.begin_frame(dec_state, previous, condition, k.reference_rot, k.root_velocity, unit);
    const int Z = kernel.z_size();
    Tensor zc = z_io.contiguous();
    std::vector<float> z(zc.data_ptr<float>(), zc.data_ptr<float>() + Z), gz(Z);
    std::vector<float> mz(Z, 0.0f), vz(Z, 0.0f);
    float d[3] = {0, 0, 0}, gd[3], md[3] = {0, 0, 0}, vd[3] = {0, 0, 0};
    float local[kCanonCount * 9], o[3], gl[kCanonCount * 9], go[3];
    energy::ActiveSet act;
    const energy::FrameEnergyInputs fin(rig, &act, k, w, any_foot(in), prev_hips.contiguous(),
                                        prev_pos.contiguous());
    const float* ph = fin.prev_hips.data_ptr<float>();
    const int every = redetect_interval(options.redetect_every, s);
    const float lr_z = float(step_of(s)), lr_d = float(step_of(s) * root_step_of(s));
    const bool adam = options.solver == EsoSolver::Adam;
    constexpr float b1 = 0.9f, b2 = 0.999f, eps = 1e-8f;
    auto adam_step = [&](float* p, const float* g, float* m, float* v, int count, float lr, int t) {
      const float c1 = 1 - std::pow(b1, float(t)), c2 = 1 - std::pow(b2, float(t));
      const float step = lr / c1, root_c2 = std::sqrt(c2);
      for (int i = 0; i < count; ++i) {
        m[i] = b1 * m[i] + (1 - b1) * g[i];
        v[i] = b2 * v[i] + (1 - b2) * g[i] * g[i];
        p[i] -= step * m[i] / (std::sqrt(v[i]) / root_c2 + eps);
      }
    };
    // The best iterate by its true energy (EsoOptions::keep_best): pairs detected there.
    double best_e = std::numeric_limits<double>::infinity();
    std::vector<float> best_z;
    float best_d[3] = {0, 0, 0};
    auto consider = [&](double e) {
      if (!(e < best_e)) return;
      best_e = e;
      best_z = z;
      std::copy(d, d + 3, best_d);
    };
    auto redetect_here = [&](int n, Clock::time_point t0) {
      return redetect(n, in, w, torch::from_blob(local, {1, kCanonCount, 3, 3}, torch::kFloat32),
                      torch::tensor({{ph[0] + o[0], ph[1] + o[1], ph[2] + o[2]}}), act, t0);
    };
    // The last iterate whose decoded pose is finite: a step that overflows (too large an alpha
    // for the energy's scale, as plain gradient descent at Adam's alpha) ends the frame's steps
    // there instead of handing NaN to the collision detector.
    std::vector<float> finite_z = z;
    float finite_d[3] = {0, 0, 0};
    bool overflowed = false;
    auto decode_finite = [&] { // decodes (z, d); false when the code or the pose is not finite
      kernel.forward(z.data(), d, local, o);
      return all_finite(z.data(), Z) && all_finite(local, kCanonCount * 9) && all_finite(o, 3);
    };
    for (int n = 0; n < s.iterations; ++n) {
      Clock::time_point t0 = Clock::now();
      if (!decode_finite()) {
        if (n == 0)
          throw Error("network: the plain decode of frame " + std::to_string(frame) +
                      " is not finite (corrupt weights or inputs)");
        z = finite_z;
        std::copy(finite_d, finite_d + 3, d);
        overflowed = true;
        break;
      }
      finite_z = z;
      std::copy(d, d + 3, finite_d);
      const bool fresh = n % every == 0;
      if (fresh && !redetect_here(n, t0)) break;
      const double e = energy::frame_energy(fin, local, o, gl, go);
      if (fresh) consider(e);
      if (n == 0) stats.energy_start = e;
      stats.forward_seconds += seconds_since(t0);
      t0 = Clock::now();
      kernel.backward(gl, go, gz.data(), gd);
      if (adam) {
        adam_step(z.data(), gz.data(), mz.data(), vz.data(), Z, lr_z, n + 1);
        adam_step(d, gd, md, vd, 3, lr_d, n + 1);
      } else {
        for (int i = 0; i < Z; ++i)
          z[i] -= lr_z * gz[i];
        for (int i = 0; i < 3; ++i)
          d[i] -= lr_d * gd[i];
      }
      stats.backward_seconds += seconds_since(t0);
      ++stats.steps;
    }
    if (!decode_finite() && !overflowed) {
      z = finite_z; // the last step overflowed: its predecessor is the last iterate
      std::copy(finite_d, finite_d + 3, d);
      kernel.forward(z.data(), d, local, o);
      overflowed = true;
    }
    stats.overflowed = overflowed;
    if (options.keep_best && !stats.skipped && stats.steps > 0) {
      Clock::time_point t0 = Clock::now();
      redetect_here(s.iterations, t0);
      consider(energy::frame_energy(fin, local, o, nullptr, nullptr));
      stats.forward_seconds += seconds_since(t0);
      z = best_z;
      std::copy(best_d, best_d + 3, d);
      stats.energy_end = best_e;
    } else {
      stats.energy_end = energy::frame_energy(fin, local, o, nullptr, nullptr);
    }
    if (stats.skipped) stats.energy_start = stats.energy_end;
    z_io = torch::from_blob(z.data(), {1, Z}, torch::kFloat32).clone();
    d_out = torch::from_blob(d, {1, 3}, torch::kFloat32).clone();
  }

  // Decodes frame t from h_enc (and the root correction d), optionally with ESO; updates the
  // decoder state. Returns the pose; `z_out` receives the final h_enc.
  CanonPose decode_frame(const Tensor& h_enc, const FrameInputs& in, const RetargetSettings& s,
                         bool eso, Tensor* z_out) {
    energy::FrameConstants k = energy::FrameConstants::build({&in});
    Tensor ref = k.reference_rot;
    if (!previous.defined()) {
      torch::NoGradGuard ng;
      previous = net::initial_previous(model, ref);
      prev_hips = energy::pose_hips({in.source.reference});
      prev_pos = energy::canon_fk(rig, ref, prev_hips).pos;
    }
    auto decode = [&](const Tensor& z, const Tensor& d, std::vector<Tensor>& hidden) {
      auto [rh, oh] = model->decode(z, condition, previous, hidden);
      return net::finish_frame(model, rh, oh, ref, k.root_velocity, unit, d);
    };

    Tensor z = h_enc.detach();
    Tensor d;
    stats = EsoFrameStats();
    if (eso && s.iterations > 0 && options.plain_steps) {
      plain_eso(in, s, k, z, d);
    } else if (eso && s.iterations > 0) {
      const EnergyWeights& w = s.weights;
      const bool feet = any_foot(in);
      z = z.clone().requires_grad_(true);
      d = torch::zeros({1, 3}).requires_grad_(true);
      const int every = redetect_interval(options.redetect_every, s);
      std::vector<torch::optim::OptimizerParamGroup> groups;
      groups.emplace_back(std::vector<Tensor>{z},
                          std::make_unique<torch::optim::AdamOptions>(step_of(s)));
      groups.emplace_back(std::vector<Tensor>{d}, std::make_unique<torch::optim::AdamOptions>(
                                                      step_of(s) * root_step_of(s)));
      torch::optim::Adam adam(std::move(groups), torch::optim::AdamOptions(step_of(s)));
      energy::ActiveSet act;
      for (int n = 0; n < s.iterations; ++n) {
        Clock::time_point t0 = Clock::now();
        std::vector<Tensor> hidden = dec_state;
        net::FrameOut f = decode(z, d, hidden);
        Tensor hips = prev_hips + f.root_velocity;
        if (n % every == 0 && !redetect(n, in, w, f.local.detach(), hips.detach(), act, t0)) break;
        Tensor e = energy_of(act, k, w, feet, f.local, hips, f.root_velocity, prev_pos);
        if (n == 0) stats.energy_start = e.item<double>();
        stats.forward_seconds += seconds_since(t0);
        t0 = Clock::now();
        adam.zero_grad();
        e.backward();
        if (options.solver == EsoSolver::GradientDescent) {
          torch::NoGradGuard ng;
          z.sub_(z.grad() * step_of(s));
          d.sub_(d.grad() * (step_of(s) * root_step_of(s)));
        } else {
          adam.step();
        }
        stats.backward_seconds += seconds_since(t0);
        ++stats.steps;
      }
      z = z.detach();
      d = d.detach();
      torch::NoGradGuard ng;
      std::vector<Tensor> hidden = dec_state;
      net::FrameOut f = decode(z, d, hidden);
      Tensor hips = prev_hips + f.root_velocity;
      stats.energy_end =
          energy_of(act, k, w, feet, f.local, hips, f.root_velocity, prev_pos).item<double>();
      if (stats.skipped) stats.energy_start = stats.energy_end;
    }
    torch::NoGradGuard ng;
    std::vector<Tensor> hidden = dec_state;
    net::FrameOut f = decode(z, d, hidden);
    dec_state = hidden;
    previous = f.previous;
    Tensor hips = prev_hips + f.root_velocity;
    prev_pos = energy::canon_fk(rig, f.local, hips).pos;
    prev_hips = hips;
    if (z_out) *z_out = z;
    CanonPose out = energy::pose_from_tensors(f.local[0], hips[0]);
    for (int c = 0; c < kCanonCount; ++c)
      if (!target_rig.present[c]) out.local[c] = Quat::Identity();
    return out;
  }

  CanonPose step(const CanonPose& src, const FrameInputs& in, const RetargetSettings& s, bool eso,
                 const Tensor* precomputed) {
    if (!started) throw Error("network: reset() must be called before step()");
    for (auto [i, j] : in.contacts)
      if (i >= uint32_t(mesh.vertex_count()) || j >= uint32_t(mesh.vertex_count()))
        throw Error("network: contact vertex " + std::to_string(std::max(i, j)) +
                    " out of range (the target has " + std::to_string(mesh.vertex_count()) +
                    " vertices)");
    Tensor h;
    {
      torch::NoGradGuard ng;
      h = precomputed ? *precomputed : model->encode(source_feature(src), &enc_state).select(1, 0);
    }
    Tensor z;
    FrameInputs anchored = in;
    anchors.apply(anchored, s.weights.foot_anchor);
    // A contact episode's first frames take more steps (EsoOptions::onset_step_factor).
    const bool holding = !in.contacts.empty();
    if (holding && !was_holding)
      onset_left = std::max(1, int(std::lround(options.onset_seconds * fps)));
    was_holding = holding;
    std::optional<RetargetSettings> boosted;
    if (onset_left > 0) {
      boosted = s;
      boosted->iterations = s.iterations * std::max(1, options.onset_step_factor);
      --onset_left;
    }
    CanonPose out = decode_frame(h, anchored, boosted ? *boosted : s, eso, &z);
    anchors.update(target_rig, anchored, out);
    if (eso && options.carry_encoder_state && !precomputed) {
      torch::NoGradGuard ng;
      enc_state.select(0, enc_state.size(0) - 1).copy_(z);
    }
    prev_source = src;
    ++frame;
    return out;
  }
};

NetworkRetargeter::NetworkRetargeter(const std::string& weights_path, const CanonRig& source_rig,
                                     const Character& target, const CanonRig& target_rig,
                                     std::shared_ptr<const GeodesicTable> geodesic,
                                     const EsoOptions& options)
    : impl_(std::make_unique<Impl>(weights_path, source_rig, target, target_rig,
                                   std::move(geodesic), options)) {}
NetworkRetargeter::~NetworkRetargeter() = default;
NetworkRetargeter::NetworkRetargeter(NetworkRetargeter&&) noexcept = default;
NetworkRetargeter& NetworkRetargeter::operator=(NetworkRetargeter&&) noexcept = default;

void NetworkRetargeter::reset(float fps) {
  impl_->reset(fps);
}

CanonPose NetworkRetargeter::step(const CanonPose& source_pose, const FrameInputs& in,
                                  const RetargetSettings& settings, bool eso) {
  if (eso) {
    RetargetSettings c = settings;
    c.method = Method::NetworkEso;
    validate(c);
  }
  return impl_->step(source_pose, in, settings, eso, nullptr);
}

std::vector<CanonPose> NetworkRetargeter::run(const std::vector<CanonPose>& source_poses,
                                              const std::vector<FrameInputs>& inputs, float fps,
                                              const RetargetSettings& settings,
                                              const ProgressFn& progress) {
  validate(settings);
  if (settings.method != Method::Network && settings.method != Method::NetworkEso &&
      settings.method != Method::NetworkIk)
    throw Error(std::string("NetworkRetargeter cannot run method ") + method_name(settings.method));
  const int n = int(inputs.size());
  if (int(source_poses.size()) < n)
    throw Error("network: fewer source poses (" + std::to_string(source_poses.size()) +
                ") than frames (" + std::to_string(n) + ")");
  Impl& I = *impl_;
  const bool eso = settings.method == Method::NetworkEso;
  I.reset(fps);
  std::vector<CanonPose> out(n);
  // The encoder sees the source alone unless ESO carries its state: run it in one call.
  Tensor encoded;
  if (!(eso && I.options.carry_encoder_state) && n > 0) {
    torch::NoGradGuard ng;
    std::vector<CanonPose> src(source_poses.begin(), source_poses.begin() + n);
    std::vector<float> f = net::source_features(I.source_rig, src, fps);
    Tensor x = torch::from_blob(f.data(), {1, n, net::kSourceFeatures}, torch::kFloat32).clone();
    encoded = I.model->encode(I.model->normalize_source(x))[0];
  }
  for (int t = 0; t < n; ++t) {
    Tensor h;
    if (encoded.defined()) h = encoded[t].unsqueeze(0);
    out[t] = I.step(source_poses[t], inputs[t], settings, eso, encoded.defined() ? &h : nullptr);
    if ((t & 7) == 0) report_progress(progress, double(t + 1) / n, method_name(settings.method));
  }
  if (settings.method == Method::NetworkIk) {
    std::vector<CanonPose> src(source_poses.begin(), source_poses.begin() + n);
    san_foot_fix(I.source_rig, src, I.target_rig, out, fps);
  }
  report_progress(progress, 1.0, method_name(settings.method));
  return out;
}

const EsoFrameStats& NetworkRetargeter::last_eso_stats() const {
  return impl_->stats;
}

std::vector<float> NetworkRetargeter::geometry_code() const {
  Tensor c = impl_->condition[0]
                 .narrow(0, net::kSkeletonFeatures, impl_->model->arch.geometry_code)
                 .contiguous();
  return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
}

const NetworkInfo& NetworkRetargeter::info() const {
  return impl_->loaded.info;
}

} // namespace tactile
