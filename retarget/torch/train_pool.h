// The data `tactile train` learns from, torch-free: generated characters of random body shapes
// (engine/generator), procedural reach/contact motions authored on them, and the shared data
// (../shared/data: the glTF characters and their clips, the CMU training corpus
// motions/cmu-train/). Used by app/cmd_train.cpp and by the tiny training test.
//
// Evaluation data is never touched here: motions/cmu/*.bvh (the shared evaluation clips), the
// shared characters' clips of held_out_shared_clips() and the bundled assets (assets/: the
// average source's contact motions and the slim / bulky / child targets) are not read;
// generated characters use random shape parameters, never the presets.
// assets/network/README.md documents the split.
//
// Link note: this file calls engine/generator and engine/io; binaries that use it link
// tactile_generator and tactile_io (the tactile CLI and test_network do).
#pragma once

#include "engine/core/progress.h"
#include "engine/generator/body_params.h"
#include "retarget/torch/train.h"

#include <random>
#include <string>
#include <vector>

namespace tactile {

/// Clips of the shared characters reserved for evaluation (the eval cases over ../shared/data
/// take their source motions from these only); training never reads them. `file` is relative to
/// the shared data folder; clip "*" reserves every clip of the file.
struct HeldOutClip {
  const char* file;
  const char* clip;
};
const std::vector<HeldOutClip>& held_out_shared_clips();
/// True when clip `clip` of the shared file `file` (relative path) is reserved for evaluation.
bool is_held_out_clip(const std::string& file, const std::string& clip);

struct TrainPool {
  std::vector<TrainSource> sources;
  std::vector<TrainTarget> targets;
  std::vector<std::string> notes; ///< what was used or skipped, one line each
};

/// Random body-shape parameters around the average adult (heights 1.1-2.0 m, girths 0.7-1.7x,
/// about one in six child-like), never equal to a preset.
gen::BodyParams random_body_params(std::mt19937_64& rng);

/// Procedural motions on a character of the canonical generated skeleton (identity rest
/// rotations, T-pose): arms folding so the hands reach the chest, the belly, the hips, the head,
/// the other arm and each other, with eased timing; about `seconds` each at 30 fps. Each call draws
/// new timings and amplitudes from `rng`. Throws tactile::Error when the skeleton lacks the
/// canonical joints.
std::vector<Motion> procedural_motions(const Character& c, std::mt19937_64& rng,
                                       float seconds = 3.0f);

struct PoolOptions {
  int generated_targets = 24; ///< random characters used as targets
  int generated_sources = 6;  ///< random characters with procedural motions as sources
  int vertices = 2500;        ///< vertex count of the generated characters
  /// Sources also perform every motion of engine/generator/motions.h (authored on their own
  /// mesh: exact contacts), besides the procedural ones.
  bool authored_motions = true;
  bool shared = true;     ///< add the shared characters and clips
  bool cmu_train = true;  ///< with `shared`, add motions/cmu-train too
  std::string shared_dir; ///< ../shared/data
  uint64_t seed = 1;
};

/// Builds the pool (generation takes a few seconds per character). progress may cancel.
TrainPool build_train_pool(const PoolOptions& options, const ProgressFn& progress = {});

/// The pool of the tiny configuration: 2 generated targets and 1 generated source with its
/// procedural motions (not the authored ones: faster), 800 vertices each, no shared data.
TrainPool tiny_train_pool(uint64_t seed, const ProgressFn& progress = {});

} // namespace tactile
