// The retargeting settings as command-line flags, shared by `retarget`, `eval`, `render` and
// `view` so every face fills the same RetargetSettings the same way.
#pragma once

#include "app/cli.h"
#include "engine/core/model.h"
#include "engine/io/io.h"
#include "retarget/canon/settings.h"

#include <nlohmann/json.hpp>

#include <climits>
#include <string>

namespace tactile::cli {

/// Holds the raw flag values; declare() adds the flags, apply() fills the settings.
struct SettingsFlags {
  std::string method;
  double lambda = NAN, beta = NAN, gamma = NAN, omega = NAN, rho = NAN, sigma = NAN;
  double geodesic_strength = NAN, root_pull = NAN, root_weight = NAN, torso_weight = NAN,
         step = NAN, root_step = NAN, fps = NAN;
  std::string geodesic, foot_anchor;
  int iters = -1;
  int redetect = INT_MIN; ///< unset
  std::string weights;
  double bvh_scale = 0; ///< --bvh-scale: BVH metres per file unit, 0 = automatic

  /// with_method: also --method (retarget, view); eval/render take --methods instead. Also
  /// --bvh-scale (how the commands read BVH inputs; not a retarget setting).
  void declare(ArgParser& p, bool with_method);
  /// Throws UsageError on a bad value (unknown method, geodesic not on/off, bad numbers).
  RetargetSettings apply(RetargetSettings s = {}) const;
  /// --bvh-scale checked (UsageError unless finite and >= 0).
  float bvh_scale_checked() const;
};

/// --map and --target-map: humanoid map overrides (JSON, map_humanoid in
/// engine/humanoid/humanoid.h) for the source and the targets (Character::map_override).
struct MapFlags {
  std::string source;               ///< --map
  std::vector<std::string> targets; ///< --target-map: once for every target, or once per target
  /// several_targets: --target-map may be repeated (render, view).
  void declare(ArgParser& p, bool several_targets);
  /// The override of target i of n; UsageError when --target-map was given neither once nor n
  /// times.
  std::string target(size_t i, size_t n) const;
};

/// Declares --bvh-scale M on a command without SettingsFlags (contacts, metrics).
void declare_bvh_scale(ArgParser& p, double* scale);
/// `scale` as LoadOptions::bvh_scale; UsageError unless finite and >= 0.
float checked_bvh_scale(double scale);

/// The keys apply_setting takes, for help texts and errors.
inline constexpr const char* kSettingKeys =
    "method, lambda, beta, gamma, omega, rho, sigma, root_pull, root_weight, torso_weight, "
    "geodesic (on/off), "
    "geodesic_strength, foot_anchor (on/off), iters, step, root_step, redetect, fps";

/// A `key=value` setting (the viewer's --set), one of kSettingKeys. Throws UsageError when
/// unknown.
void apply_setting(RetargetSettings& s, const std::string& key_value);

nlohmann::json settings_to_json(const RetargetSettings& s);

/// The source character, the motion to retarget (from --motion, or --clip of the source) and
/// the target, loaded and checked. A --motion file must be on the source's skeleton (same joint
/// names; the order may differ).
struct LoadedInputs {
  Asset source;
  Asset target;
  Motion motion;
  std::string motion_label;          ///< file and clip, for reports
  std::vector<std::string> warnings; ///< the loaders' (load_asset_noting), "FILE: what"
};
/// load_asset, its warnings (skipped primitives, a node pose off the bind pose, BVH units...)
/// appended to `warnings` as "FILE: what": a command prints them before its long work, so a
/// mesh the loader left out is explained before an error that needs it.
/// `bvh_scale`: LoadOptions::bvh_scale (metres per BVH unit, 0 = automatic).
Asset load_asset_noting(const std::string& file, std::vector<std::string>& warnings,
                        float bvh_scale = 0.0f);

LoadedInputs load_inputs(const std::string& source, const std::string& motion,
                         const std::string& clip, const std::string& target,
                         float bvh_scale = 0.0f);

/// Moves a motion of another file onto `s` by joint names (bind_motion.h: the rests may differ,
/// as a BVH written from a glTF rig); throws tactile::Error naming the file when a joint of s is
/// missing from it.
Motion motion_for_skeleton(const Skeleton& s, const Skeleton& from, const Motion& m,
                           const std::string& file);

/// The ground-truth motion of a case (metrics.h, MetricsCase::reference): the first clip of
/// `file` (.glb/.gltf/.bvh, the motion authored on the target), moved onto the target's
/// skeleton `target` by joint names. Throws tactile::Error naming the file when it holds no
/// motion or its skeleton is not the target's.
Motion load_reference(const Skeleton& target, const std::string& file);

} // namespace tactile::cli
