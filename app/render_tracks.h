// What `tactile render` (and the demo) show: the source with its motion, then every target
// retargeted with every requested method, each as a render::Track carrying its overlays
// (source self-contacts and their transferred target pairs with one colour per contact kind,
// penetrating triangles of each result, feet in contact) and its label and metric lines.
// The Retargeter does the work; this file only turns its results into tracks.
#pragma once

#include "engine/core/model.h"
#include "engine/core/progress.h"
#include "engine/render/compose.h"
#include "retarget/canon/settings.h"
#include "retarget/metrics/metrics.h"

#include <memory>
#include <string>
#include <vector>

namespace tactile::app {

/// A target character to retarget onto, with its label (e.g. the file name).
struct RenderTarget {
  std::shared_ptr<const Character> character;
  std::string label;
};

/// One row of the metrics table: a (target, method) result.
struct MethodResult {
  std::string target, method;
  bool has_metrics = false;
  Metrics metrics;
  double seconds = 0;
};

struct BuiltTracks {
  std::vector<render::Track> tracks; ///< source first, then target x method in order
  std::vector<MethodResult> results;
  std::vector<std::string> warnings;
  /// The source's facing in its rest pose (humanoid facing_yaw): the front view's yaw.
  float front_yaw = 0.0f;
};

/// "rest" (the target in its rest pose, no retarget) and the Retargeter's methods.
std::vector<std::string> render_method_names();
/// Throws tactile::Error naming the unknown method and listing the known ones.
void check_render_method(const std::string& name);

/// Builds the tracks. `methods` are render_method_names(); `settings` are the shared retarget
/// settings (the method field is overridden per method); `max_frames` > 0 limits the retarget to
/// the first source frames. A source without a mesh is drawn with bone tubes (and has no
/// self-contacts). progress may cancel (throws Cancelled).
BuiltTracks build_tracks(std::shared_ptr<const Character> source,
                         std::shared_ptr<const Motion> motion, const std::string& source_label,
                         const std::vector<RenderTarget>& targets,
                         const std::vector<std::string>& methods, const RetargetSettings& settings,
                         int max_frames = 0, const ProgressFn& progress = {});

/// A plain-text table of the results (one line per target and method).
std::string metrics_table(const std::vector<MethodResult>& results);

} // namespace tactile::app
