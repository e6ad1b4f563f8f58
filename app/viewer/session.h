// The viewer's document and its worker thread. The Session owns what is open (source character,
// its motion, the targets), one Retargeter per target, and the current results; every slow step
// (loading files, building Retargeters, retargeting, the "live" re-solve of one frame) runs on a
// single worker thread so the window stays responsive. The UI thread posts requests and, once
// per drawn frame, takes what the worker published (a new SceneState after an open or a
// retarget, a LivePatch after a live re-solve, messages). A newer request cancels the running
// one (progress callbacks then throw Cancelled); a cancelled or failed retarget leaves the last
// result in place and reports why.
#pragma once

#include "engine/core/model.h"
#include "engine/render/colors.h"
#include "retarget/canon/settings.h"
#include "retarget/metrics/metrics.h"

#include <array>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace tactile::viewer {

/// What to open: file paths as the CLI takes them (empty motion = a clip of the source).
struct OpenRequest {
  std::string source, motion, clip;
  std::vector<std::string> targets;
  float bvh_scale = 0.0f;   ///< LoadOptions::bvh_scale of the files (view --bvh-scale)
  std::string source_map{}; ///< view --map (Character::map_override of the source)
  std::vector<std::string> target_maps{}; ///< view --target-map: once for all, or once per target
};

/// Loaded inputs (the LoadFn's result): the source with the motion on its skeleton, targets.
struct LoadedInputs {
  OpenRequest resolved; ///< the request with defaults filled in (shown in the file fields)
  std::shared_ptr<const Character> source;
  std::shared_ptr<const Motion> motion;
  std::string source_label;
  std::vector<std::shared_ptr<const Character>> targets;
  std::vector<std::string> target_labels;
  std::vector<std::string> warnings;
};

/// Loads an OpenRequest (the CLI's loader in `tactile view`); throws tactile::Error.
using LoadFn = std::function<LoadedInputs(const OpenRequest&)>;

/// One target with its current result, as the UI draws it.
struct TargetState {
  std::string label;                          ///< e.g. "bulky"
  std::shared_ptr<const Character> character; ///< drawable (bone tubes added when mesh-less)
  std::shared_ptr<const Character> original;  ///< as loaded (for export)
  std::shared_ptr<const Motion> motion;       ///< the result (null: not retargeted yet)
  std::vector<render::FrameOverlay> overlays;
  std::array<std::vector<int>, 2> feet;
  std::string method;
  bool has_metrics = false;
  Metrics metrics;
  double seconds = 0;
};

/// Everything the UI needs to draw after an open or a retarget.
struct SceneState {
  int generation = 0; ///< increases with every open (live patches of older ones are dropped)
  bool new_characters = false; ///< true after an open (meshes to upload, camera to frame)
  OpenRequest request;
  std::shared_ptr<const Character> source; ///< drawable
  std::shared_ptr<const Motion> motion;
  std::string source_label;
  std::vector<render::FrameOverlay> source_overlays;
  std::array<std::vector<int>, 2> source_feet;
  std::vector<TargetState> targets;
  RetargetSettings settings; ///< of the current results
};

/// A re-solved frame for every target (live mode).
struct LivePatch {
  int generation = 0;
  int frame = 0;
  std::vector<Motion> poses;                 ///< per target, a one-frame Motion
  std::vector<std::vector<int>> penetrating; ///< per target, flagged triangles
};

struct Message {
  enum Kind { Info, Warning, Error } kind = Info;
  std::string text;
};

class Session {
public:
  explicit Session(LoadFn load);
  /// Cancels the running job and joins the worker.
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  /// Loads the request, builds the Retargeters and retargets with `settings`. Replaces every
  /// queued request (and cancels the running one).
  void open(const OpenRequest& request, const RetargetSettings& settings);
  /// Retargets every target with `settings` (cancels a running job, drops queued live solves).
  void retarget(const RetargetSettings& settings);
  /// Re-solves frame `frame` of every target with `settings` (coalesced: only the newest
  /// pending live request runs). Ignored before the first open has finished.
  void solve_live(const RetargetSettings& settings, int frame);
  /// Asks the running job to stop.
  void cancel();

  bool busy() const { return busy_.load(); }
  double progress() const { return progress_.load(); }
  std::string stage() const;

  std::optional<SceneState> take_scene();
  std::optional<LivePatch> take_live();
  std::vector<Message> take_messages();
  /// Blocks until no job is queued or running, or `seconds` passed; returns true when idle.
  bool wait_idle(double seconds) const;

private:
  struct Job {
    enum Kind { Open, Retarget, Live } kind = Open;
    OpenRequest request;
    RetargetSettings settings;
    int frame = 0;
  };
  struct Work; // worker-side state (characters, Retargeters, results)

  void post(Job job, bool replace_all);
  void loop();
  void run_job(const Job& job);
  void do_open(const Job& job);
  void do_retarget(const RetargetSettings& settings, bool new_characters);
  void do_live(const Job& job);
  void message(Message::Kind kind, std::string text);
  bool report(double fraction, const std::string& stage);

  LoadFn load_;
  std::unique_ptr<Work> work_;
  mutable std::mutex mutex_;
  mutable std::condition_variable cv_, idle_cv_;
  std::deque<Job> queue_;
  std::optional<int> running_; ///< Job::Kind of the running job
  bool stop_ = false;
  std::atomic<bool> cancel_{false}, busy_{false};
  std::atomic<double> progress_{0.0};
  std::string stage_;
  std::optional<SceneState> scene_;
  std::optional<LivePatch> live_;
  std::vector<Message> messages_;
  std::thread thread_;
};

} // namespace tactile::viewer
