// Training the geometry-conditioned RNN (paper 3.2, 4) weakly supervised on the energy: no
// ground truth, the loss is the mean over the frames of 60-frame clips of E_full(t) (Eq. 1-9,
// retarget/torch/energy_torch.h), each clip retargeted from a source (character + motion) to
// a target character. Torch-free interface; the loop is in train.cpp.
//
// Per step: one target character (drawn from the pool), `batch` windows of `clip_frames`
// frames drawn from the source motions (clips shorter than a window are played forth and back),
// at 30 fps or, for motions of 50 fps and more, at the native rate (each motion is analysed
// once: its self-contacts on the source mesh and its foot contacts, as the pipeline does at
// test time; contacts reach the target through the vertex correspondence). Collision pairs for
// E_int are found on the detached output of every frame, then penalised differentiably.
// Adam (NKN: beta1 0.5, gradient-norm clip 25), learning rate decayed by a cosine to 10 %.
#pragma once

#include "engine/core/model.h"
#include "engine/core/progress.h"
#include "retarget/canon/settings.h"
#include "retarget/torch/network.h"

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace tactile {

/// A source of training motions: a character (it needs a mesh for self-contacts; without one,
/// its clips carry foot contacts only) and motions on its skeleton.
struct TrainSource {
  std::string label;
  Character character;
  std::vector<Motion> motions;
  /// How often its windows are drawn relative to the others (per motion, times the square
  /// root of the motion's length).
  double weight = 1.0;
};

/// A target character (needs a mesh).
struct TrainTarget {
  std::string label;
  Character character;
};

struct TrainOptions {
  NetworkArchitecture architecture;
  int steps = 0;        ///< stop after this many steps (0: the time limit alone)
  double minutes = 0;   ///< stop after this much training time (0: the step limit alone)
  int batch = 8;        ///< windows per step
  int clip_frames = 60; ///< frames per window
  /// LibTorch intra-op threads. 1 is the measured best on the shared 2 cores: with 2, the
  /// OpenMP workers spin-wait through the serial parts (78 % of the samples in libgomp).
  int threads = 1;
  uint64_t seed = 1;
  double learning_rate = 5e-4;
  double beta1 = 0.5;       ///< Adam beta1 (NKN)
  double grad_clip = 25;    ///< gradient-norm clip (NKN)
  int point_samples = 2048; ///< target vertices the PointNet sees per step (all when fewer)
  /// Fraction of the windows drawn around a self-contact frame (TrainingSet::draw); 0: windows
  /// by motion weight alone (about 5 % of the frames have self-contacts).
  double contact_windows = 0;
  EnergyWeights weights;      ///< of the training loss (E_full)
  std::string out;            ///< final weights (written atomically; required)
  std::string checkpoint;     ///< checkpoint file; empty = out + ".ckpt"
  int checkpoint_every = 200; ///< steps between checkpoints (and one at the end)
  bool resume = false;        ///< continue from the checkpoint (same architecture required)
  std::string csv;            ///< loss curve CSV, rewritten at each log (empty: none)
  int log_every = 10;         ///< steps averaged per log entry
  std::string record;         ///< JSON text stored in the weights' training record (command, split)
  /// Throws tactile::Error on bad values (no limit, batch < 1, clip_frames < 4, ...).
  void validate() const;
};

/// The ~2-minute configuration of `tactile train --tiny` and of the test suite: a small
/// network, small batches, few steps.
TrainOptions tiny_train_options();

/// One point of the loss curve: means over the log_every steps before `step`.
struct TrainLogEntry {
  int step = 0;
  double seconds = 0; ///< training time so far (excluding data preparation)
  double loss = 0;    ///< mean E_full per frame (weighted sum)
  // Unweighted per-frame means of each term.
  double j2j = 0, penetration = 0, foot = 0, weak_rotation = 0, weak_root = 0, ee = 0;
  double clips_per_second = 0;
  double eta_seconds = 0; ///< estimated time to the step or time limit
  double learning_rate = 0;
};

struct TrainCallbacks {
  ProgressFn progress;                              ///< data preparation; may cancel
  std::function<void(const TrainLogEntry&)> on_log; ///< each log entry
  /// After each checkpoint, with the curve so far (e.g. to redraw a PNG).
  std::function<void(const std::vector<TrainLogEntry>&)> on_checkpoint;
  /// Polled every step; returning true stops training (as if a limit was reached).
  std::function<bool()> stop;
};

struct TrainResult {
  int steps = 0;      ///< total steps (including resumed ones)
  double seconds = 0; ///< total training time
  double prepare_seconds = 0;
  int motions = 0;        ///< prepared motions (rate versions included)
  int frames = 0;         ///< their frames
  int contact_frames = 0; ///< frames with at least one self-contact
  std::vector<TrainLogEntry> history;
  /// Mean E_full per frame on a fixed validation set (the same windows, one batch per target
  /// for up to 8 targets, drawn with a separate seed) before the first and after the last step of
  /// this run.
  double validation_start = 0, validation_end = 0;
  // Where the training time went (this run).
  double forward_seconds = 0;  ///< network + FK + skinning + energy, collision detection excluded
  double detect_seconds = 0;   ///< collision detection for E_int (detached, per frame)
  double backward_seconds = 0; ///< backward pass and optimiser step
};

/// Trains and writes options.out (and checkpoints). Throws tactile::Error on bad options, no
/// usable source or target, unmappable skeletons, or a checkpoint of another architecture.
TrainResult train_network(const std::vector<TrainSource>& sources,
                          const std::vector<TrainTarget>& targets, const TrainOptions& options,
                          const TrainCallbacks& callbacks = {});

/// The loss curve as CSV text (header + one row per entry).
std::string train_history_csv(const std::vector<TrainLogEntry>& history);

} // namespace tactile
