// The training set of `tactile train`, torch-free: source motions analysed once (canonical
// poses, self-contacts on the source mesh, foot contacts; a half-rate copy of fast motions),
// targets prepared once (rig, correspondence index, collision detector, geodesic table, point
// features), and the windows a training step draws, expressed for one target (SourceFrames,
// transferred contact pairs, foot flags). See train.h for the sampling.
#pragma once

#include "engine/geometry/collision.h"
#include "engine/geometry/geodesic.h"
#include "retarget/contacts/correspondence.h"
#include "retarget/torch/frame_inputs.h"
#include "retarget/torch/network_collisions.h"
#include "retarget/torch/train.h"

#include <array>
#include <memory>
#include <random>
#include <string>
#include <unordered_map>
#include <vector>

namespace tactile::net {

struct PreparedMotion {
  std::string label;
  CanonRig rig; ///< source rig (build_source_rig)
  float fps = 30;
  std::vector<CanonPose> poses;
  /// Per frame, the source contact vertex pairs (hand vertex, other vertex).
  std::vector<std::vector<std::pair<uint32_t, uint32_t>>> contacts;
  std::vector<std::array<bool, 4>> feet; ///< per frame, kFootCanonJoints order
  /// Correspondence features of the source vertices that occur in contacts.
  std::unordered_map<uint32_t, CorrespondenceFeature> contact_features;
  double weight = 1; ///< sampling weight
  int contact_frames = 0;
};

struct PreparedTarget {
  std::string label;
  const Character* character = nullptr;
  CanonRig rig;
  std::unique_ptr<CorrespondenceIndex> index;
  std::unique_ptr<EnergyCollisions> collisions;
  std::shared_ptr<GeodesicTable> geodesic; ///< null when the weights need none
  std::vector<float> points;               ///< point_features(rig)
  /// (motion << 32 | source vertex) -> target vertex, filled on demand.
  std::unordered_map<uint64_t, uint32_t> correspondence;
};

/// One window retargeted to one target.
struct Window {
  int motion = 0, target = 0;
  std::vector<CanonPose> source;                                    ///< T source poses
  std::vector<SourceFrame> frames;                                  ///< T, for the target
  std::vector<std::vector<std::pair<uint32_t, uint32_t>>> contacts; ///< target vertex pairs
  std::vector<std::array<bool, 4>> feet;
};

class TrainingSet {
public:
  /// Analyses every motion and prepares every target (see the file comment). The sources and
  /// targets must outlive the set. Throws tactile::Error when nothing usable remains.
  TrainingSet(const std::vector<TrainSource>& sources, const std::vector<TrainTarget>& targets,
              const EnergyWeights& weights, const ProgressFn& progress = {});

  const std::vector<PreparedMotion>& motions() const { return motions_; }
  std::vector<PreparedTarget>& targets() { return targets_; }
  int frames() const;
  int contact_frames() const;

  /// Draws a motion (by weight) and a start; `frames` poses, played forth and back when the
  /// motion is shorter. With probability `contact_windows` the window is drawn around a
  /// self-contact frame instead: a motion with self-contacts (by weight), one of its contact
  /// frames uniformly, a start that puts it inside the window.
  std::pair<int, int> draw(std::mt19937_64& rng, int frames, double contact_windows = 0) const;
  /// The window [start, start + frames) of `motion` for `target`.
  Window window(int motion, int start, int frames, int target);

  /// Per-channel mean and standard deviation of the source features over every frame
  /// (kSourceFeatures each; std floored at 0.01).
  void feature_statistics(std::vector<float>& mean, std::vector<float>& stddev) const;

private:
  std::vector<PreparedMotion> motions_;
  std::vector<PreparedTarget> targets_;
  std::discrete_distribution<int> pick_;
  std::discrete_distribution<int> pick_contact_;     ///< motions with self-contacts (weight 0 else)
  std::vector<std::vector<int>> contact_frame_list_; ///< per motion, its self-contact frames
};

} // namespace tactile::net
