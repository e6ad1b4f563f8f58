#include "retarget/torch/frame_optimizer.h"

#include "retarget/contacts/adjacent_bones.h"
#include "retarget/contacts/vertex_groups.h"

#include "engine/core/error.h"
#include "engine/geometry/collision.h"
#include "retarget/penetration/cone_field.h"
#include "retarget/torch/active_set.h"
#include "retarget/torch/energy_torch.h"
#include "retarget/torch/frame_energy.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>
#include <limits>
#include <optional>

// OpenBLAS's own thread count (libtorch's BLAS here): its worker threads spin-wait with
// sched_yield between the small GEMMs of a batch-1 energy. Weak: absent with another BLAS.
extern "C" void openblas_set_num_threads(int) __attribute__((weak));

namespace tactile {

using energy::Tensor;

namespace {

torch::TensorOptions f32() {
  return torch::TensorOptions().dtype(torch::kFloat32);
}

bool finite(const CanonPose& p) {
  for (const Quat& q : p.local)
    if (!q.coeffs().allFinite() || q.coeffs().squaredNorm() < 1e-12f) return false;
  return p.hips.allFinite();
}

bool finite(const SourceFrame& s) {
  if (!finite(s.reference) || !s.root_velocity.allFinite()) return false;
  for (const Vec3& v : s.ee_velocity)
    if (!v.allFinite()) return false;
  return true;
}

void check_options(const FrameOptimizerOptions& o) {
  if (o.redetect_every < -1) throw Error("redetect_every must be -1, 0 or positive");
  if (!(o.gradient_tolerance >= 0) || !std::isfinite(o.gradient_tolerance))
    throw Error("gradient_tolerance must be a non-negative number");
  if (o.threads < 0) throw Error("threads must not be negative");
  if (o.skip_adjacent_hops < -1) throw Error("skip_adjacent_hops must be -1 (off) or more");
}

RetargetSettings checked(const RetargetSettings& s) {
  RetargetSettings c = s;
  c.method = Method::Optimize; // validate() then requires iterations >= 1 and step > 0
  validate(c);
  return s;
}

void set_threads(int n) {
  if (n <= 0) return;
  at::set_num_threads(n);
  if (openblas_set_num_threads) openblas_set_num_threads(n);
}

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

bool needs_table(const EnergyWeights& w) {
  return w.beta > 0 && w.geodesic && w.geodesic_strength > 0;
}

// Per-frame constants and the active set of one collision detection.
struct FrameState {
  Tensor warm_rot;  // [1, 22, 3, 3]
  Tensor prev_hips; // [1, 3]
  Tensor prev_pos;  // [1, 22, 3] previous frame's joint positions
  energy::FrameConstants k;
  bool any_foot = false;
  energy::ActiveSet active; // rebuilt at each detection
  int colliding = 0;
};

} // namespace

struct FrameOptimizer::Impl {
  RetargetSettings settings;
  FrameOptimizerOptions options;
  CanonRig target_rig;
  energy::TorchRig rig;
  int vertex_count = 0;
  std::vector<std::array<uint32_t, 3>> triangles;
  std::optional<CollisionDetector> detector;
  std::shared_ptr<const GeodesicTable> table;
  FrameSolveStats stats;
  energy::ActiveSetBuilder active_builder;
  std::vector<TrianglePair> found, rest_pairs, kept;
  std::vector<Vec3> posed, rest_pose;
  std::vector<int> triangle_owner; // dominant canonical owner per triangle (-1: static)
  std::array<std::array<int, kCanonCount>, kCanonCount> hops{}; // bones apart (present joints)
  std::vector<float> weights;
  Mesh mesh; // kept for building a geodesic table later (set_settings)

  Impl(const Character& target, const CanonRig& trig, const CanonRig& srig,
       const RetargetSettings& s, const FrameOptimizerOptions& o,
       std::shared_ptr<const GeodesicTable> geo)
      : settings(checked(s)), options(o), target_rig(trig), table(std::move(geo)) {
    check_options(options);
    // The source side comes in through SourceFrame (source_frames() uses h_A and the leg
    // ratio); here the source rig is only checked.
    if (!(srig.height > 0) || !(srig.leg_length > 0))
      throw Error("source rig has no height or leg length");
    set_threads(options.threads);
    if (target.has_mesh() && int(trig.skin_joint.size()) != target.mesh.vertex_count())
      throw Error(target.source_path, "canonical rig does not match the character's mesh");
    rig = energy::TorchRig::build(trig);
    hops = canonical_bone_hops(trig);
    if (target.has_mesh()) {
      vertex_count = target.mesh.vertex_count();
      triangles = target.mesh.triangles;
      triangle_owner = dominant_triangle_owners(trig, triangles);
      std::vector<int> groups(triangle_owner);
      for (int& g : groups)
        if (g < 0) g = kCanonCount; // static triangles: one group tested against all
      mesh = target.mesh;
      detector.emplace(target.mesh.positions, target.mesh.triangles, std::move(groups),
                       group_filter());
      rest_pose = target.mesh.positions;
      find_rest_pairs();
      active_builder = energy::ActiveSetBuilder(vertex_count, triangles);
      if (table && table->vertex_count() != vertex_count)
        throw Error(target.source_path, "geodesic table built on another mesh");
      if (!table && needs_table(settings.weights))
        table = std::make_shared<GeodesicTable>(target.mesh);
    }
    if (target.has_mesh()) mesh = target.mesh;
  }

  // Groups = canonical owners; adjacent bone pairs (retarget/contacts/adjacent_bones.h) are
  // not tested.
  GroupFilter group_filter() const {
    GroupFilter f = GroupFilter::all(kCanonCount + 1);
    const BonePairTable skip = skipped_bone_pairs(hops, mesh.positions, triangles, triangle_owner,
                                                  options.skip_adjacent_hops);
    for (int a = 0; a < kCanonCount; ++a)
      for (int b = 0; b < kCanonCount; ++b)
        if (skip[a][b]) f.allow(a, b, false);
    return f;
  }

  void find_rest_pairs() {
    rest_pairs.clear();
    if (!detector) return;
    detector->update(rest_pose);
    detector->intersecting(rest_pairs);
  }

  void set_options(const FrameOptimizerOptions& o) {
    check_options(o);
    bool refilter = o.skip_adjacent_hops != options.skip_adjacent_hops;
    options = o;
    set_threads(options.threads);
    if (refilter && detector) {
      detector->set_filter(group_filter());
      find_rest_pairs();
    }
  }

  void set_settings(const RetargetSettings& s) {
    settings = checked(s);
    if (vertex_count > 0 && !table && needs_table(settings.weights))
      table = std::make_shared<GeodesicTable>(mesh);
  }

  FrameState prepare(const FrameInputs& in, const CanonPose& warm) {
    if (!finite(in.source)) throw Error("frame inputs: non-finite source frame");
    if (!finite(warm)) throw Error("frame inputs: non-finite pose");
    const CanonPose& prev = in.previous ? *in.previous : in.source.reference;
    if (!finite(prev)) throw Error("frame inputs: non-finite previous frame");
    for (auto [i, j] : in.contacts)
      if (i >= uint32_t(vertex_count) || j >= uint32_t(vertex_count))
        throw Error("frame inputs: contact vertex " + std::to_string(std::max(i, j)) +
                    " out of range (the target has " + std::to_string(vertex_count) + " vertices)");
    FrameState st;
    st.warm_rot = energy::pose_rotations({warm});
    Tensor prev_rot = energy::pose_rotations({prev});
    st.prev_hips = energy::pose_hips({prev});
    st.prev_pos = energy::canon_fk(rig, prev_rot, st.prev_hips).pos;
    st.k = energy::FrameConstants::build({&in});
    st.any_foot =
        std::any_of(in.foot_contact.begin(), in.foot_contact.end(), [](bool b) { return b; });
    return st;
  }

  // Collision detection on the detached pose, then the active vertex subset.
  void detect(FrameState& st, const FrameInputs& in, const Tensor& local, const Tensor& hips) {
    const EnergyWeights& w = settings.weights;
    Clock::time_point t0 = Clock::now();
    found.clear();
    if (detector && w.beta > 0) {
      // The fast CPU path (Eigen canonical FK and skinning) on detached values.
      CanonPose pose = energy::pose_from_tensors(local[0], hips[0]);
      canon_skin(target_rig, canon_fk(target_rig, pose), posed);
      detector->update(posed);
      detector->intersecting(found);
      if (options.ignore_rest_intersections && !rest_pairs.empty()) {
        kept.clear();
        std::set_difference(found.begin(), found.end(), rest_pairs.begin(), rest_pairs.end(),
                            std::back_inserter(kept));
        found.swap(kept);
      }
      PenetrationWeighting pw;
      pw.geodesic = w.geodesic;
      pw.strength = float(w.geodesic_strength);
      static const GeodesicTable empty;
      penetration_weights(table ? *table : empty, triangles, found, pw, weights);
    }
    ++stats.detections;
    st.colliding = int(found.size());
    // Subset: contact vertices, then the colliding triangles' vertices.
    static const std::vector<std::pair<uint32_t, uint32_t>> no_contacts;
    st.active = active_builder.build(rig, w.lambda > 0 ? in.contacts : no_contacts, found, weights,
                                     w.sigma);
    stats.colliding_pairs = st.colliding;
    stats.skinned_vertices = std::max(stats.skinned_vertices, st.active.rows.size());
    stats.detect_seconds += seconds_since(t0);
  }

  energy::Terms terms(const FrameState& st, const Tensor& local, const Tensor& hips) {
    const EnergyWeights& w = settings.weights;
    energy::CanonFk fk = energy::canon_fk(rig, local, hips);
    energy::Terms t;
    st.active.add_terms(rig, fk, t);
    if (st.any_foot && w.gamma > 0) t.foot = energy::e_foot(rig, fk.pos, st.prev_pos, st.k);
    if (w.rho > 0)
      t.weak_rotation = energy::e_weak_rotation(rig, local, st.k.reference_rot, w.torso_weight);
    t.weak_root = energy::e_weak_root(hips - st.prev_hips,
                                      energy::weak_root_target(st.k, st.prev_hips, w.root_pull));
    if (w.omega > 0) t.ee = energy::e_ee(rig, fk.pos, st.prev_pos, st.k.ee_velocity);
    return t;
  }

  // E_full(t) at local rotations [1, 22, 3, 3] and root velocity ob [1, 3] (a scalar): one fused
  // autograd node (frame_energy.h) or, with fused_energy off, the op-based terms.
  Tensor energy_at(const FrameState& st, const Tensor& local, const Tensor& ob) {
    if (!options.fused_energy)
      return energy::e_full(terms(st, local, st.prev_hips + ob), settings.weights).sum();
    return energy::fused_frame_energy(
               {rig, &st.active, st.k, settings.weights, st.any_foot, st.prev_hips, st.prev_pos},
               local, ob)
        .sum();
  }

  CanonPose solve(const FrameInputs& in, const CanonPose& warm) {
    stats = FrameSolveStats();
    FrameState st = prepare(in, warm);
    Tensor aa = torch::zeros({1, kCanonCount, 3}, f32()).requires_grad_(true);
    Tensor ob = (energy::pose_hips({warm}) - st.prev_hips).requires_grad_(true);
    auto local_of = [&](const Tensor& a) {
      return torch::matmul(st.warm_rot, energy::axis_angle_to_matrix(a));
    };
    // The best iterate by its true E_full, i.e. evaluated with the pairs detected at that very
    // pose: the warm start, each re-detection point and (verify_final) the last iterate.
    bool fresh = false; // pairs were just detected at the current parameters
    double best_e = std::numeric_limits<double>::infinity();
    Tensor best_aa, best_ob;
    auto consider = [&](double e) {
      if (e < best_e) {
        best_e = e;
        best_aa = aa.detach().clone();
        best_ob = ob.detach().clone();
      }
    };
    // One energy + gradient evaluation (timed).
    auto evaluate_grad = [&]() {
      Clock::time_point t0 = Clock::now();
      Tensor e = energy_at(st, local_of(aa), ob);
      e.backward();
      ++stats.evaluations;
      if (fresh) consider(e.item<double>()), fresh = false;
      stats.energy_seconds += seconds_since(t0);
      return e;
    };
    auto detect_now = [&]() {
      torch::NoGradGuard ng;
      detect(st, in, local_of(aa), st.prev_hips + ob);
      fresh = true;
    };
    auto grad_small = [&]() {
      double g =
          std::max(aa.grad().abs().max().item<double>(), ob.grad().abs().max().item<double>());
      return g < options.gradient_tolerance;
    };
    const int iters = settings.iterations;
    const int every = redetect_interval(options.redetect_every, settings);

    detect_now();
    Tensor e0 = evaluate_grad();
    stats.energy_start = e0.item<double>();
    stats.energy_end = stats.energy_start;
    if (grad_small()) return warm;

    if (options.solver == FrameSolver::Adam) {
      std::vector<torch::optim::OptimizerParamGroup> groups;
      groups.emplace_back(std::vector<Tensor>{aa},
                          std::make_unique<torch::optim::AdamOptions>(step_of(settings)));
      groups.emplace_back(std::vector<Tensor>{ob}, std::make_unique<torch::optim::AdamOptions>(
                                                       step_of(settings) * root_step_of(settings)));
      torch::optim::Adam opt(std::move(groups), torch::optim::AdamOptions(step_of(settings)));
      for (int it = 0; it < iters; ++it) {
        if (it > 0) {
          if (it % every == 0) detect_now();
          opt.zero_grad();
          evaluate_grad();
          if (grad_small()) break;
        }
        Clock::time_point t0 = Clock::now();
        opt.step();
        stats.step_seconds += seconds_since(t0);
        ++stats.iterations;
      }
    } else {
      torch::optim::LBFGSOptions lo(1.0);
      lo.history_size(10).line_search_fn("strong_wolfe");
      lo.tolerance_grad(options.gradient_tolerance).tolerance_change(1e-12);
      int budget = iters;
      bool first = true;
      torch::optim::LBFGS opt(std::vector<Tensor>{aa, ob}, lo);
      while (budget > 0) {
        int round = std::min(every, budget);
        if (!first) detect_now();
        first = false;
        static_cast<torch::optim::LBFGSOptions&>(opt.param_groups()[0].options())
            .max_iter(round)
            .max_eval(round);
        int before = stats.evaluations;
        Clock::time_point t0 = Clock::now();
        double inside = stats.energy_seconds;
        opt.step([&]() {
          opt.zero_grad();
          return evaluate_grad();
        });
        stats.step_seconds += seconds_since(t0) - (stats.energy_seconds - inside);
        int used = stats.evaluations - before;
        budget -= std::max(1, used);
        stats.iterations += 1;
        if (used < round) break; // converged (gradient or change tolerance)
      }
    }
    torch::NoGradGuard ng;
    if (options.verify_final) {
      detect_now();
      Clock::time_point t0 = Clock::now();
      consider(energy_at(st, local_of(aa), ob).item<double>());
      stats.energy_seconds += seconds_since(t0);
      aa.copy_(best_aa);
      ob.copy_(best_ob);
      stats.energy_end = best_e;
    } else {
      stats.energy_end = energy_at(st, local_of(aa), ob).item<double>();
    }
    if (options.verify_final && best_e >= stats.energy_start) return warm; // no improvement
    Tensor local = local_of(aa);
    Tensor hips = st.prev_hips + ob;
    CanonPose out = energy::pose_from_tensors(local[0], hips[0]);
    for (int k = 0; k < kCanonCount; ++k)
      if (!target_rig.present[k]) out.local[k] = Quat::Identity();
    return out;
  }

  EnergyBreakdown evaluate(const FrameInputs& in, const CanonPose& pose) {
    torch::NoGradGuard ng;
    FrameState st = prepare(in, pose);
    Tensor local = st.warm_rot;
    Tensor hips = energy::pose_hips({pose});
    FrameSolveStats keep = stats;
    detect(st, in, local, hips);
    stats = keep;
    energy::Terms t = terms(st, local, hips);
    auto val = [](const Tensor& x) { return x.defined() ? x.sum().item<double>() : 0.0; };
    const EnergyWeights& w = settings.weights;
    EnergyBreakdown b;
    b.j2j = val(t.j2j);
    b.penetration = val(t.penetration);
    // Terms skipped for zero weight are still reported.
    energy::CanonFk fk = energy::canon_fk(rig, local, hips);
    b.foot = val(energy::e_foot(rig, fk.pos, st.prev_pos, st.k));
    b.weak_rotation = val(energy::e_weak_rotation(rig, local, st.k.reference_rot, w.torso_weight));
    b.weak_root = val(t.weak_root);
    b.ee = val(energy::e_ee(rig, fk.pos, st.prev_pos, st.k.ee_velocity));
    b.total = weighted_total(b, w);
    b.colliding_pairs = st.colliding;
    b.contact_pairs = int(in.contacts.size());
    return b;
  }
};

FrameOptimizer::FrameOptimizer(const Character& target, const CanonRig& target_rig,
                               const CanonRig& source_rig, const RetargetSettings& settings,
                               const FrameOptimizerOptions& options,
                               std::shared_ptr<const GeodesicTable> geodesic)
    : impl_(std::make_unique<Impl>(target, target_rig, source_rig, settings, options,
                                   std::move(geodesic))) {}
FrameOptimizer::~FrameOptimizer() = default;
FrameOptimizer::FrameOptimizer(FrameOptimizer&&) noexcept = default;
FrameOptimizer& FrameOptimizer::operator=(FrameOptimizer&&) noexcept = default;

CanonPose FrameOptimizer::solve(const FrameInputs& in, const CanonPose& warm_start) {
  return impl_->solve(in, warm_start);
}
const FrameSolveStats& FrameOptimizer::last_stats() const {
  return impl_->stats;
}
EnergyBreakdown FrameOptimizer::evaluate(const FrameInputs& in, const CanonPose& pose) {
  return impl_->evaluate(in, pose);
}
void FrameOptimizer::set_settings(const RetargetSettings& settings) {
  impl_->set_settings(settings);
}
void FrameOptimizer::set_options(const FrameOptimizerOptions& options) {
  impl_->set_options(options);
}
const RetargetSettings& FrameOptimizer::settings() const {
  return impl_->settings;
}
const FrameOptimizerOptions& FrameOptimizer::options() const {
  return impl_->options;
}

int FrameOptimizer::rest_intersection_count() const {
  return int(impl_->rest_pairs.size());
}

} // namespace tactile
