// The training loop of the geometry-conditioned RNN (see train.h).
#include "retarget/torch/train.h"

#include "engine/core/error.h"
#include "engine/core/files.h"
#include "retarget/torch/network_model.h"
#include "retarget/torch/train_data.h"

#include <chrono>
#include <cmath>
#include <numeric>
#include <sstream>

namespace tactile {

using net::Tensor;

void TrainOptions::validate() const {
  architecture.validate();
  if (steps < 0) throw Error("training: --steps must not be negative");
  if (!(minutes >= 0) || !std::isfinite(minutes))
    throw Error("training: --minutes must not be negative");
  if (steps == 0 && minutes == 0) throw Error("training: give a step limit or a time limit");
  if (batch < 1) throw Error("training: --batch must be at least 1");
  if (clip_frames < 4) throw Error("training: clip frames must be at least 4");
  if (threads < 0) throw Error("training: --threads must not be negative");
  if (!(learning_rate > 0) || !std::isfinite(learning_rate))
    throw Error("training: learning rate must be a positive number");
  if (!(beta1 >= 0 && beta1 < 1)) throw Error("training: beta1 must be in [0, 1)");
  if (!(grad_clip > 0)) throw Error("training: gradient clip must be positive");
  if (point_samples < 1) throw Error("training: point samples must be at least 1");
  if (!(contact_windows >= 0 && contact_windows <= 1))
    throw Error("training: --contact-windows must be in [0, 1]");
  if (checkpoint_every < 1) throw Error("training: checkpoint interval must be at least 1");
  if (log_every < 1) throw Error("training: log interval must be at least 1");
  if (out.empty()) throw Error("training: an output weights path is required (--out)");
  RetargetSettings s;
  s.weights = weights;
  tactile::validate(s);
}

TrainOptions tiny_train_options() {
  TrainOptions o;
  o.architecture.encoder_hidden = 64;
  o.architecture.encoder_layers = 1;
  o.architecture.decoder_hidden = 64;
  o.architecture.decoder_layers = 1;
  o.architecture.point_hidden = 32;
  o.architecture.geometry_code = 16;
  o.steps = 60;
  o.batch = 4;
  o.clip_frames = 30;
  o.learning_rate = 5e-4;
  o.point_samples = 512;
  o.log_every = 5;
  o.checkpoint_every = 30;
  return o;
}

std::string train_history_csv(const std::vector<TrainLogEntry>& history) {
  std::ostringstream os;
  os << "step,seconds,loss,j2j,penetration,foot,weak_rotation,weak_root,ee,clips_per_second,"
        "learning_rate\n";
  os.precision(8);
  for (const auto& e : history)
    os << e.step << ',' << e.seconds << ',' << e.loss << ',' << e.j2j << ',' << e.penetration << ','
       << e.foot << ',' << e.weak_rotation << ',' << e.weak_root << ',' << e.ee << ','
       << e.clips_per_second << ',' << e.learning_rate << '\n';
  return os.str();
}

namespace {

nlohmann::json entry_json(const TrainLogEntry& e) {
  return {{"step", e.step},
          {"seconds", e.seconds},
          {"loss", e.loss},
          {"j2j", e.j2j},
          {"penetration", e.penetration},
          {"foot", e.foot},
          {"weak_rotation", e.weak_rotation},
          {"weak_root", e.weak_root},
          {"ee", e.ee},
          {"clips_per_second", e.clips_per_second},
          {"learning_rate", e.learning_rate}};
}

TrainLogEntry entry_from_json(const nlohmann::json& j) {
  TrainLogEntry e;
  e.step = j.at("step").get<int>();
  e.seconds = j.at("seconds").get<double>();
  e.loss = j.at("loss").get<double>();
  e.j2j = j.at("j2j").get<double>();
  e.penetration = j.at("penetration").get<double>();
  e.foot = j.at("foot").get<double>();
  e.weak_rotation = j.at("weak_rotation").get<double>();
  e.weak_root = j.at("weak_root").get<double>();
  e.ee = j.at("ee").get<double>();
  e.clips_per_second = j.at("clips_per_second").get<double>();
  e.learning_rate = j.at("learning_rate").get<double>();
  return e;
}

nlohmann::json weights_json(const EnergyWeights& w) {
  return {{"lambda", w.lambda},
          {"beta", w.beta},
          {"gamma", w.gamma},
          {"omega", w.omega},
          {"rho", w.rho},
          {"sigma", w.sigma},
          {"geodesic", w.geodesic},
          {"geodesic_strength", w.geodesic_strength},
          {"root_pull", w.root_pull},
          {"root_weight", w.root_weight},
          {"torso_weight", w.torso_weight}};
}

nlohmann::json sizes_json(const NetworkArchitecture& a) {
  return {{"encoder_hidden", a.encoder_hidden}, {"encoder_layers", a.encoder_layers},
          {"decoder_hidden", a.decoder_hidden}, {"decoder_layers", a.decoder_layers},
          {"point_hidden", a.point_hidden},     {"geometry_code", a.geometry_code}};
}

// Sums of the per-frame terms over a step, for logging (unweighted means per frame).
struct StepValues {
  double loss = 0, j2j = 0, penetration = 0, foot = 0, weak_rotation = 0, weak_root = 0, ee = 0;
  void add(const StepValues& o) {
    loss += o.loss, j2j += o.j2j, penetration += o.penetration, foot += o.foot;
    weak_rotation += o.weak_rotation, weak_root += o.weak_root, ee += o.ee;
  }
};

double mean_of(const Tensor& t) {
  return t.defined() ? t.detach().mean().item<double>() : 0.0;
}

class Trainer {
public:
  Trainer(net::TrainingSet& set, const TrainOptions& o, net::RetargetNet net, uint64_t seed)
      : set_(set), o_(o), net_(std::move(net)), rng_(seed) {}

  std::mt19937_64& rng() { return rng_; }
  double detect_seconds = 0;

  // The windows of one step: one target, `batch` (motion, start) pairs.
  struct Batch {
    int target = 0;
    std::vector<std::pair<int, int>> windows;
  };
  Batch draw(std::mt19937_64& rng) {
    Batch b;
    b.target = std::uniform_int_distribution<int>(0, int(set_.targets().size()) - 1)(rng);
    for (int i = 0; i < o_.batch; ++i)
      b.windows.push_back(set_.draw(rng, o_.clip_frames, o_.contact_windows));
    return b;
  }
  Batch draw() { return draw(rng_); }

  // One forward pass over a batch on its target; returns the loss (graph kept unless under
  // NoGradGuard). all_points: the PointNet sees every vertex (validation) instead of a sample.
  Tensor loss(const Batch& batch, StepValues& v, bool all_points = false) {
    const int B = int(batch.windows.size()), T = o_.clip_frames, N = B * T;
    const int ti = batch.target;
    net::PreparedTarget& target = set_.targets()[ti];
    const energy::TorchRig& trig = torch_rig(ti);
    std::vector<net::Window> ws;
    for (auto [m, start] : batch.windows)
      ws.push_back(set_.window(m, start, T, ti));
    // Inputs.
    std::vector<float> feats(size_t(N) * net::kSourceFeatures), units(B);
    std::vector<FrameInputs> fis(N);
    std::vector<const FrameInputs*> ptrs(N);
    std::vector<CanonPose> first(B);
    std::vector<std::vector<std::pair<uint32_t, uint32_t>>> contacts(N);
    for (int b = 0; b < B; ++b) {
      const net::PreparedMotion& m = set_.motions()[ws[b].motion];
      std::vector<float> f = net::source_features(m.rig, ws[b].source, m.fps);
      std::copy(f.begin(), f.end(), feats.begin() + size_t(b) * T * net::kSourceFeatures);
      units[b] = net::velocity_unit(target.rig, m.fps);
      first[b] = ws[b].frames[0].reference;
      for (int t = 0; t < T; ++t) {
        FrameInputs& fi = fis[b * T + t];
        fi.source = ws[b].frames[t];
        for (int j = 0; j < 4; ++j)
          fi.foot_contact[j] = ws[b].feet[t][j];
        ptrs[b * T + t] = &fi;
        contacts[b * T + t] = ws[b].contacts[t];
      }
    }
    energy::FrameConstants k = energy::FrameConstants::build(ptrs);
    Tensor x =
        torch::from_blob(feats.data(), {B, T, net::kSourceFeatures}, torch::kFloat32).clone();
    Tensor unit = torch::from_blob(units.data(), {B, 1}, torch::kFloat32).clone();
    Tensor ref = k.reference_rot.view({B, T, kCanonCount, 3, 3});
    Tensor oab = k.root_velocity.view({B, T, 3});
    Tensor hips0 = energy::pose_hips(first);

    // Network.
    Tensor cond = net::target_condition(net_, target.rig, sample_points(target, all_points))
                      .unsqueeze(0)
                      .expand({B, net_->condition_size()});
    Tensor h = net_->encode(net_->normalize_source(x));
    Tensor prev = net::initial_previous(net_, ref.select(1, 0));
    std::vector<Tensor> hidden = net_->initial_decoder_state(B);
    std::vector<Tensor> locals, vels;
    for (int t = 0; t < T; ++t) {
      auto [rh, oh] = net_->decode(h.select(1, t), cond, prev, hidden);
      net::FrameOut f = net::finish_frame(net_, rh, oh, ref.select(1, t), oab.select(1, t), unit);
      prev = f.previous;
      locals.push_back(f.local);
      vels.push_back(f.root_velocity);
    }
    Tensor local = torch::stack(locals, 1).reshape({N, kCanonCount, 3, 3});
    Tensor vel = torch::stack(vels, 1);
    Tensor hips_bt = hips0.unsqueeze(1) + vel.cumsum(1);
    // h_B(t-1) for E_weak's root target (EnergyWeights::root_pull); not detached: with kappa 1
    // the term is ||h_B(t) - h_copy(t)||^2 over the window.
    Tensor prev_hips =
        torch::cat({hips0.unsqueeze(1), hips_bt.narrow(1, 0, T - 1)}, 1).reshape({N, 3});
    Tensor hips = hips_bt.reshape({N, 3});
    vel = vel.reshape({N, 3});
    energy::CanonFk fk = energy::canon_fk(trig, local, hips);
    Tensor pos0 = energy::canon_fk(trig, ref.select(1, 0), hips0).pos;
    Tensor prev_pos =
        torch::cat({pos0.unsqueeze(1), fk.pos.view({B, T, kCanonCount, 3}).narrow(1, 0, T - 1)}, 1)
            .reshape({N, kCanonCount, 3});

    // Energy.
    const EnergyWeights& w = o_.weights;
    energy::Terms terms;
    const bool geometric = w.lambda > 0 || w.beta > 0;
    if (geometric) {
      Tensor verts = energy::canon_skin(fk, energy::skin_rows_all(trig));
      const int V = int(verts.size(1));
      if (w.lambda > 0) {
        energy::ContactPairs cp = energy::ContactPairs::build(contacts, V);
        terms.j2j = energy::e_j2j(verts, cp);
      }
      if (w.beta > 0) {
        auto t0 = std::chrono::steady_clock::now();
        pen_.triangles = target.collisions->triangles();
        pen_.sigma = w.sigma;
        pen_.pairs.assign(N, {});
        pen_.weights.assign(N, {});
        Tensor vd = verts.detach().contiguous();
        for (int n = 0; n < N; ++n) {
          target.collisions->detect(vd.data_ptr<float>() + size_t(n) * V * 3, w,
                                    target.geodesic.get(), found_, pair_weights_);
          for (size_t p = 0; p < found_.size(); ++p) {
            pen_.pairs[n].push_back(found_[p].first);
            pen_.pairs[n].push_back(found_[p].second);
          }
          pen_.weights[n] = pair_weights_;
        }
        detect_seconds +=
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        terms.penetration = energy::e_int(trig, verts, pen_);
      }
    }
    if (w.gamma > 0) terms.foot = energy::e_foot(trig, fk.pos, prev_pos, k.foot_flags);
    terms.weak_rotation = energy::e_weak_rotation(trig, local, k.reference_rot, w.torso_weight);
    terms.weak_root = energy::e_weak_root(vel, energy::weak_root_target(k, prev_hips, w.root_pull));
    terms.ee = energy::e_ee(trig, fk.pos, prev_pos, k.ee_velocity);
    Tensor loss = energy::e_full(terms, w).mean();
    v.loss = loss.item<double>();
    v.j2j = mean_of(terms.j2j);
    v.penetration = mean_of(terms.penetration);
    v.foot = mean_of(terms.foot);
    v.weak_rotation = mean_of(terms.weak_rotation);
    v.weak_root = mean_of(terms.weak_root);
    v.ee = mean_of(terms.ee);
    return loss;
  }

private:
  const energy::TorchRig& torch_rig(int ti) {
    if (rigs_.empty()) rigs_.resize(set_.targets().size());
    if (!rigs_[ti])
      rigs_[ti] =
          std::make_unique<energy::TorchRig>(energy::TorchRig::build(set_.targets()[ti].rig));
    return *rigs_[ti];
  }

  Tensor sample_points(const net::PreparedTarget& t, bool every) {
    const int V = int(t.points.size() / net::kPointFeatures);
    Tensor all = torch::from_blob(const_cast<float*>(t.points.data()), {V, net::kPointFeatures},
                                  torch::kFloat32);
    if (every || V <= o_.point_samples) return all.clone();
    std::vector<int64_t> idx(V);
    std::iota(idx.begin(), idx.end(), 0);
    for (int i = 0; i < o_.point_samples; ++i)
      std::swap(idx[i], idx[std::uniform_int_distribution<int>(i, V - 1)(rng_)]);
    Tensor sel = torch::from_blob(idx.data(), {o_.point_samples}, torch::kInt64).clone();
    return all.index_select(0, sel);
  }

  net::TrainingSet& set_;
  const TrainOptions& o_;
  net::RetargetNet net_;
  std::mt19937_64 rng_;
  std::vector<std::unique_ptr<energy::TorchRig>> rigs_;
  energy::PenetrationPairs pen_;
  std::vector<TrianglePair> found_;
  std::vector<float> pair_weights_;
};

std::string optimizer_bytes(torch::optim::Adam& opt) {
  torch::serialize::OutputArchive a;
  opt.save(a);
  std::ostringstream os;
  a.save_to(os);
  return os.str();
}

void load_optimizer(torch::optim::Adam& opt, const std::string& bytes, const std::string& path) {
  try {
    torch::serialize::InputArchive a;
    std::istringstream is(bytes);
    a.load_from(is);
    opt.load(a);
  } catch (const c10::Error& e) {
    throw Error(path, "checkpoint optimizer state unreadable");
  }
}

} // namespace

TrainResult train_network(const std::vector<TrainSource>& sources,
                          const std::vector<TrainTarget>& targets, const TrainOptions& o,
                          const TrainCallbacks& cb) {
  o.validate();
  check_writable(o.out);
  const std::string ckpt = o.checkpoint.empty() ? o.out + ".ckpt" : o.checkpoint;
  check_writable(ckpt);
  if (!o.csv.empty()) check_writable(o.csv);
  nlohmann::json record = nlohmann::json::object();
  if (!o.record.empty()) {
    try {
      record = nlohmann::json::parse(o.record);
    } catch (const std::exception&) {
      throw Error("training: the record is not valid JSON");
    }
  }
  net::set_torch_threads(o.threads);

  auto t_prep = std::chrono::steady_clock::now();
  net::TrainingSet set(sources, targets, o.weights, cb.progress);
  TrainResult result;
  result.prepare_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_prep).count();
  result.motions = int(set.motions().size());
  result.frames = set.frames();
  result.contact_frames = set.contact_frames();

  torch::manual_seed(o.seed);
  net::RetargetNet model(o.architecture);
  int step = 0;
  double seconds = 0;
  std::string rng_state;
  std::string optimizer_state;
  if (o.resume) {
    net::LoadedNetwork c = net::load_network(ckpt);
    if (!(c.info.architecture == o.architecture))
      throw Error(ckpt, "checkpoint architecture (" + c.info.architecture.describe() +
                            ") differs from the requested one (" + o.architecture.describe() + ")");
    if (!c.training.contains("state") || !c.blobs.count("optimizer"))
      throw Error(ckpt, "not a training checkpoint (no optimizer state)");
    model = c.net;
    const auto& st = c.training.at("state");
    step = st.at("step").get<int>();
    seconds = st.at("seconds").get<double>();
    rng_state = st.at("rng").get<std::string>();
    for (const auto& e : st.at("history"))
      result.history.push_back(entry_from_json(e));
    optimizer_state = c.blobs.at("optimizer");
  } else {
    std::vector<float> mean, sd;
    set.feature_statistics(mean, sd);
    torch::NoGradGuard ng;
    model->source_mean.copy_(
        torch::from_blob(mean.data(), {net::kSourceFeatures}, torch::kFloat32));
    model->source_std.copy_(torch::from_blob(sd.data(), {net::kSourceFeatures}, torch::kFloat32));
  }
  model->train();
  torch::optim::Adam opt(model->parameters(),
                         torch::optim::AdamOptions(o.learning_rate).betas({o.beta1, 0.999}));
  if (!optimizer_state.empty()) load_optimizer(opt, optimizer_state, ckpt);
  Trainer trainer(set, o, model, o.seed);
  if (!rng_state.empty()) {
    std::istringstream is(rng_state);
    is >> trainer.rng();
  }

  auto training_json = [&](bool with_state) {
    nlohmann::json j;
    j["record"] = record;
    j["sizes"] = sizes_json(o.architecture);
    j["options"] = {{"steps", o.steps},
                    {"minutes", o.minutes},
                    {"batch", o.batch},
                    {"clip_frames", o.clip_frames},
                    {"seed", o.seed},
                    {"learning_rate", o.learning_rate},
                    {"beta1", o.beta1},
                    {"grad_clip", o.grad_clip},
                    {"point_samples", o.point_samples},
                    {"contact_windows", o.contact_windows},
                    {"threads", o.threads},
                    {"weights", weights_json(o.weights)}};
    j["data"] = {{"motions", result.motions},
                 {"frames", result.frames},
                 {"contact_frames", result.contact_frames}};
    nlohmann::json tl = nlohmann::json::array();
    for (const auto& t : set.targets())
      tl.push_back(t.label);
    j["data"]["targets"] = tl;
    nlohmann::json ml = nlohmann::json::array();
    for (const auto& m : set.motions())
      ml.push_back(m.label);
    j["data"]["motion_labels"] = ml;
    j["steps_done"] = step;
    j["seconds"] = seconds;
    if (!result.history.empty()) j["final"] = entry_json(result.history.back());
    j["validation"] = {{"start", result.validation_start}, {"end", result.validation_end}};
    if (with_state) {
      std::ostringstream os;
      os << trainer.rng();
      nlohmann::json h = nlohmann::json::array();
      for (const auto& e : result.history)
        h.push_back(entry_json(e));
      j["state"] = {{"step", step}, {"seconds", seconds}, {"rng", os.str()}, {"history", h}};
    }
    return j;
  };
  auto checkpoint = [&]() {
    net::save_network(ckpt, model, training_json(true), {{"optimizer", optimizer_bytes(opt)}});
    if (cb.on_checkpoint) cb.on_checkpoint(result.history);
  };

  auto done = [&]() {
    if (o.steps > 0 && step >= o.steps) return true;
    if (o.minutes > 0 && seconds >= o.minutes * 60) return true;
    return false;
  };
  auto fraction = [&]() {
    double f = 0;
    if (o.steps > 0) f = std::max(f, double(step) / o.steps);
    if (o.minutes > 0) f = std::max(f, seconds / (o.minutes * 60));
    return std::min(1.0, f);
  };
  // The fixed validation set: one batch per target (at most kValidationTargets, spread over
  // the list), drawn with its own seed.
  std::vector<Trainer::Batch> validation;
  {
    constexpr int kValidationTargets = 8;
    std::mt19937_64 vrng(o.seed ^ 0x9e3779b97f4a7c15ull);
    const int nt = int(set.targets().size()), nv = std::min(nt, kValidationTargets);
    for (int i = 0; i < nv; ++i) {
      Trainer::Batch b = trainer.draw(vrng);
      b.target = i * nt / nv;
      validation.push_back(b);
    }
  }
  auto validate_now = [&]() {
    torch::NoGradGuard ng;
    double sum = 0;
    for (const auto& b : validation) {
      StepValues v;
      trainer.loss(b, v, true);
      sum += v.loss;
    }
    return sum / double(validation.size());
  };
  result.validation_start = validate_now();
  trainer.detect_seconds = 0;
  const double pi = std::acos(-1.0);
  StepValues acc;
  int acc_steps = 0, skipped = 0;
  double window_start = seconds;
  while (!done()) {
    if (cb.stop && cb.stop()) break;
    auto t0 = std::chrono::steady_clock::now();
    double lr = o.learning_rate * (0.1 + 0.45 * (1 + std::cos(pi * fraction())));
    if (step < 20) lr *= double(step + 1) / 20;
    for (auto& g : opt.param_groups())
      static_cast<torch::optim::AdamOptions&>(g.options()).lr(lr);
    StepValues v;
    opt.zero_grad();
    const double detect_before = trainer.detect_seconds;
    Tensor loss = trainer.loss(trainer.draw(), v);
    auto t1 = std::chrono::steady_clock::now();
    result.forward_seconds +=
        std::chrono::duration<double>(t1 - t0).count() - (trainer.detect_seconds - detect_before);
    if (std::isfinite(v.loss)) {
      loss.backward();
      torch::nn::utils::clip_grad_norm_(model->parameters(), o.grad_clip);
      opt.step();
      acc.add(v);
      ++acc_steps;
      result.backward_seconds +=
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    } else if (++skipped > 20) {
      throw Error("training: the loss is not finite (more than 20 steps skipped)");
    }
    ++step;
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (step % o.log_every == 0 || done()) {
      TrainLogEntry e;
      e.step = step;
      e.seconds = seconds;
      double n = std::max(1, acc_steps);
      e.loss = acc.loss / n, e.j2j = acc.j2j / n, e.penetration = acc.penetration / n;
      e.foot = acc.foot / n, e.weak_rotation = acc.weak_rotation / n;
      e.weak_root = acc.weak_root / n, e.ee = acc.ee / n;
      double dt = seconds - window_start;
      e.clips_per_second = dt > 0 ? acc_steps * o.batch / dt : 0;
      double per_step = acc_steps > 0 ? dt / acc_steps : 0;
      double eta = 1e30;
      if (o.steps > 0) eta = std::min(eta, (o.steps - step) * per_step);
      if (o.minutes > 0) eta = std::min(eta, o.minutes * 60 - seconds);
      e.eta_seconds = std::max(0.0, eta);
      e.learning_rate = lr;
      result.history.push_back(e);
      if (cb.on_log) cb.on_log(e);
      if (!o.csv.empty()) write_file_atomic(o.csv, train_history_csv(result.history));
      acc = StepValues();
      acc_steps = 0;
      window_start = seconds;
    }
    if (step % o.checkpoint_every == 0 && !done()) checkpoint();
  }
  result.detect_seconds = trainer.detect_seconds;
  result.validation_end = validate_now();
  checkpoint();
  model->eval();
  net::save_network(o.out, model, training_json(false));
  result.steps = step;
  result.seconds = seconds;
  return result;
}

} // namespace tactile
