// tactile train: trains the geometry-conditioned RNN on the energy (retarget/torch/train.h) from
// generated characters and motions and the shared training data; writes the weights, a
// checkpoint (for --resume), the loss curve as CSV and PNG.
#include "app/cli.h"
#include "app/train_plot.h"
#include "engine/core/error.h"
#include "engine/core/files.h"
#include "retarget/torch/train.h"
#include "retarget/torch/train_pool.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace tactile::cli {
namespace {

std::string duration(double s) {
  int t = int(std::lround(std::max(0.0, s)));
  char buf[32];
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%dh%02dm", t / 3600, (t / 60) % 60);
  else
    std::snprintf(buf, sizeof buf, "%dm%02ds", t / 60, t % 60);
  return buf;
}

int run(int argc, char** argv) {
  std::string out, checkpoint, csv, png, data;
  double minutes = NAN, lr = NAN;
  double lambda = NAN, beta = NAN, gamma = NAN, omega = NAN, rho = NAN, sigma = NAN;
  double root_pull = NAN, root_weight = NAN, torso_weight = NAN, contact_windows = NAN;
  double geodesic_strength = NAN;
  std::string geodesic;
  int steps = -1, batch = -1, threads = -1, seed = 1, targets = -1, sources = -1, vertices = -1;
  int enc_h = -1, enc_l = -1, dec_h = -1, dec_l = -1, log_every = -1, checkpoint_every = -1;
  bool tiny = false, resume = false, no_shared = false, quiet = false;
  ArgParser p("train",
              "--out WEIGHTS [--minutes M | --steps N] [--batch B] [--tiny] [--resume] ...",
              "Trains the geometry-conditioned RNN weakly supervised on E_full (no ground truth)\n"
              "on 60-frame clips: generated characters of random body shapes (targets, and\n"
              "sources with procedural contact motions) and the shared training data (glTF\n"
              "characters and clips, motions/cmu-train). Evaluation data (motions/cmu/*.bvh, the\n"
              "shared clips reserved for evaluation and the bundled assets) is never read. Writes "
              "WEIGHTS, WEIGHTS.ckpt (--resume),\n"
              "WEIGHTS.csv and WEIGHTS.png (loss curve).");
  p.option("--out", "WEIGHTS", "trained weights to write", &out)
      .option("--minutes", "M", "training time limit (default 40 unless --steps)", &minutes)
      .option("--steps", "N", "step limit", &steps)
      .option("--batch", "B", "windows per step (default 8; tiny 4)", &batch)
      .option("--threads", "N", "LibTorch threads (default 1: measured faster)", &threads)
      .option("--seed", "S", "random seed (default 1)", &seed)
      .flag("--tiny", "the ~2-minute configuration of the test suite", &tiny)
      .flag("--resume", "continue from the checkpoint", &resume)
      .option("--checkpoint", "FILE", "checkpoint file (default WEIGHTS.ckpt)", &checkpoint)
      .option("--checkpoint-every", "N", "steps between checkpoints", &checkpoint_every)
      .option("--csv", "FILE", "loss curve CSV (default WEIGHTS.csv)", &csv)
      .option("--png", "FILE", "loss curve PNG (default WEIGHTS.png)", &png)
      .option("--log-every", "N", "steps per logged point", &log_every)
      .option("--data", "DIR", "shared data folder (default ../shared/data or $TACTILE_DATA)",
              &data)
      .flag("--no-shared", "generated data only", &no_shared)
      .option("--targets", "N", "generated target characters (default 24)", &targets)
      .option("--sources", "N", "generated source characters (default 6)", &sources)
      .option("--vertices", "N", "vertices of generated characters (default 2500)", &vertices)
      .option("--lr", "X", "Adam learning rate", &lr)
      .option("--encoder-hidden", "N", "encoder GRU size", &enc_h)
      .option("--encoder-layers", "N", "encoder GRU layers", &enc_l)
      .option("--decoder-hidden", "N", "decoder GRU size", &dec_h)
      .option("--decoder-layers", "N", "decoder GRU layers", &dec_l)
      .option("--lambda", "X", "weight of E_j2j in the loss", &lambda)
      .option("--beta", "X", "weight of E_int", &beta)
      .option("--gamma", "X", "weight of E_foot", &gamma)
      .option("--omega", "X", "weight of E_ee", &omega)
      .option("--rho", "X", "weight of the rotations in E_weak", &rho)
      .option("--sigma", "X", "cone distance field parameter of E_int", &sigma)
      .option("--root-pull", "K",
              "0..1: E_weak's root target pulled back to the copy's root path (0 = the paper's "
              "term)",
              &root_pull)
      .option("--root-weight", "X", "weight of E_weak's root term (the paper's: 1)", &root_weight)
      .option("--torso-weight", "X",
              "E_weak's rotation weight on the torso joints, times rho (the paper's: 1)",
              &torso_weight)
      .option("--contact-windows", "P",
              "0..1: fraction of the windows drawn around a self-contact frame (default 0)",
              &contact_windows)
      .option("--geodesic", "on|off", "geodesic weights in E_int", &geodesic)
      .option("--geodesic-strength", "S", "0..1", &geodesic_strength)
      .flag("--quiet", "no progress output", &quiet);
  if (!p.parse(argc, argv)) return 0;
  if (out.empty()) throw UsageError("--out is required");

  TrainOptions o = tiny ? tiny_train_options() : TrainOptions{};
  if (steps >= 0) o.steps = steps;
  if (!std::isnan(minutes)) o.minutes = minutes;
  if (!tiny && steps < 0 && std::isnan(minutes)) o.minutes = 40;
  if (batch > 0) o.batch = batch;
  if (threads >= 0) o.threads = threads;
  if (seed < 0) throw UsageError("--seed must not be negative");
  o.seed = uint64_t(seed);
  if (!std::isnan(lr)) o.learning_rate = lr;
  if (enc_h > 0) o.architecture.encoder_hidden = enc_h;
  if (enc_l > 0) o.architecture.encoder_layers = enc_l;
  if (dec_h > 0) o.architecture.decoder_hidden = dec_h;
  if (dec_l > 0) o.architecture.decoder_layers = dec_l;
  if (log_every > 0) o.log_every = log_every;
  if (checkpoint_every > 0) o.checkpoint_every = checkpoint_every;
  auto set = [](double v, double& dst) {
    if (!std::isnan(v)) dst = v;
  };
  set(lambda, o.weights.lambda);
  set(beta, o.weights.beta);
  set(gamma, o.weights.gamma);
  set(omega, o.weights.omega);
  set(rho, o.weights.rho);
  set(sigma, o.weights.sigma);
  set(root_pull, o.weights.root_pull);
  set(root_weight, o.weights.root_weight);
  set(torso_weight, o.weights.torso_weight);
  set(contact_windows, o.contact_windows);
  set(geodesic_strength, o.weights.geodesic_strength);
  if (!geodesic.empty()) {
    if (geodesic != "on" && geodesic != "off")
      throw UsageError("--geodesic takes on or off, got '" + geodesic + "'");
    o.weights.geodesic = geodesic == "on";
  }
  o.out = out;
  o.checkpoint = checkpoint;
  o.resume = resume;
  o.csv = csv.empty() ? out + ".csv" : csv;
  if (png.empty()) png = out + ".png";
  try {
    o.validate();
  } catch (const Error& e) {
    throw UsageError(e.what());
  }
  check_writable(out);
  check_writable(o.csv);
  check_writable(png);

  std::string command = "tactile";
  for (int i = 0; i < argc; ++i)
    command += std::string(" ") + argv[i];
  ProgressBar bar("train: data", quiet);
  TrainPool pool;
  if (tiny) {
    pool = tiny_train_pool(o.seed, bar.callback());
  } else {
    PoolOptions po;
    if (targets >= 0) po.generated_targets = targets;
    if (sources >= 0) po.generated_sources = sources;
    if (vertices > 0) po.vertices = vertices;
    po.shared = !no_shared;
    po.shared_dir = !data.empty()                 ? data
                    : std::getenv("TACTILE_DATA") ? std::getenv("TACTILE_DATA")
                                                  : TACTILE_SHARED_DATA;
    po.seed = o.seed;
    pool = build_train_pool(po, bar.callback());
  }
  bar.finish();
  if (!quiet)
    for (const auto& n : pool.notes)
      std::fprintf(stderr, "train: %s\n", n.c_str());
  nlohmann::json record;
  record["command"] = command;
  record["pool"] = pool.notes;
  nlohmann::json held = {"motions/cmu/*.bvh (shared evaluation clips)",
                         "assets/ (bundled average source motions, slim/bulky/child targets)"};
  for (const HeldOutClip& h : held_out_shared_clips())
    held.push_back(std::string(h.file) + ": " + h.clip);
  record["held_out"] = held;
  o.record = record.dump();

  TrainCallbacks cb;
  ProgressBar prep("train: analysing", quiet);
  cb.progress = prep.callback();
  bool prep_done = false;
  cb.on_log = [&](const TrainLogEntry& e) {
    if (!prep_done) {
      prep.finish();
      prep_done = true;
    }
    if (quiet) return;
    char total[24] = "";
    if (o.steps > 0) std::snprintf(total, sizeof total, "/%d", o.steps);
    std::fprintf(stderr,
                 "train: step %d%s  loss %.5g | j2j %.3g int %.3g foot %.3g rot %.3g root %.3g "
                 "ee %.3g | %.2f clips/s | lr %.2g | %s elapsed, ETA %s\n",
                 e.step, total, e.loss, e.j2j, e.penetration, e.foot, e.weak_rotation, e.weak_root,
                 e.ee, e.clips_per_second, e.learning_rate, duration(e.seconds).c_str(),
                 duration(e.eta_seconds).c_str());
  };
  cb.on_checkpoint = [&](const std::vector<TrainLogEntry>& h) { write_loss_plot(png, h); };
  TrainResult r = train_network(pool.sources, pool.targets, o, cb);
  if (!prep_done) prep.finish();
  write_loss_plot(png, r.history);
  std::printf("%s: %d steps in %s (data preparation %s; %d motions, %d frames, %d with "
              "self-contacts)\n",
              out.c_str(), r.steps, duration(r.seconds).c_str(),
              duration(r.prepare_seconds).c_str(), r.motions, r.frames, r.contact_frames);
  std::printf("time: forward %.0f s (network, FK, skinning, energy), collision detection %.0f s, "
              "backward + Adam %.0f s; validation E_full %.5g -> %.5g\n",
              r.forward_seconds, r.detect_seconds, r.backward_seconds, r.validation_start,
              r.validation_end);
  if (!r.history.empty()) {
    const TrainLogEntry& f = r.history.front();
    const TrainLogEntry& l = r.history.back();
    std::printf("loss %.5g -> %.5g (first and last logged means); curve: %s, %s\n", f.loss, l.loss,
                o.csv.c_str(), png.c_str());
  }
  return 0;
}

} // namespace

TACTILE_COMMAND("train", "train the retargeting network on the energy", run);

} // namespace tactile::cli
