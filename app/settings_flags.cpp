#include "app/settings_flags.h"

#include "engine/core/error.h"
#include "retarget/contacts/bind_motion.h"

#include <cmath>

namespace tactile::cli {

void SettingsFlags::declare(ArgParser& p, bool with_method) {
  if (with_method)
    p.option("--method", "M", "copy | copy-ik | optimize | network | network+eso | network+ik",
             &method);
  p.option("--lambda", "X", "weight of the self-contact term E_j2j", &lambda)
      .option("--beta", "X", "weight of the interpenetration term E_int", &beta)
      .option("--gamma", "X", "weight of the foot-contact term E_foot", &gamma)
      .option("--omega", "X", "weight of the end-effector term E_ee", &omega)
      .option("--rho", "X", "weight of the joint rotations in E_weak", &rho)
      .option("--sigma", "X",
              "cone distance field parameter of E_int (the energy's; the penetration figure is "
              "always measured at 0.5, as `tactile metrics` does by default)",
              &sigma)
      .option("--root-pull", "K",
              "0..1: E_weak's root velocity target pulled back to the copy's root path "
              "(default 1; 0 = the paper's term)",
              &root_pull)
      .option("--root-weight", "X",
              "weight of E_weak's root term (default 1000; the paper's E_weak: 1)", &root_weight)
      .option("--torso-weight", "X",
              "E_weak's rotation weight on the spine, neck and head as a multiple of "
              "rho (default 10; the paper's: 1)",
              &torso_weight)
      .option("--geodesic", "on|off",
              "geodesic weights of Eq. 5 in E_int (the energy's; the penetration figure always "
              "weighs pairs geodesically)",
              &geodesic)
      .option("--foot-anchor", "on|off",
              "E_foot measures a planted foot's displacement from where it was planted (on, "
              "default) or from the previous frame (off: the paper's Eq. 6)",
              &foot_anchor)
      .option("--geodesic-strength", "S", "0..1: w = (1-S) + S w_geodesic", &geodesic_strength)
      .option("--iters", "N", "optimiser iterations per frame (optimize) / ESO steps", &iters)
      .option("--step", "A",
              "optimiser step (Adam learning rate) / ESO alpha (default 0.003 optimize, 0.1 ESO)",
              &step)
      .option("--root-step", "S",
              "the root velocity's step as a fraction of --step (default 0.003 optimize, 0.03 ESO)",
              &root_step)
      .option("--redetect", "N",
              "E_int's colliding pairs re-detected every N optimiser iterations / ESO steps "
              "(0: the method's default, 10)",
              &redetect)
      .option("--fps", "F",
              "output frame rate (default: the source's); the solve and its figures are at the "
              "source's rate, the output resampled",
              &fps)
      .option("--weights", "FILE", "trained network weights (default: bundled)", &weights);
  declare_bvh_scale(p, &bvh_scale);
}

void declare_bvh_scale(ArgParser& p, double* scale) {
  p.option("--bvh-scale", "M",
           "BVH inputs: metres per file unit (default: automatic, from the figure's height)",
           scale);
}

void MapFlags::declare(ArgParser& p, bool several_targets) {
  p.option("--map", "MAP.json",
           "humanoid map override for the source {\"Hips\": \"pelvis\", ...} (see info --map)",
           &source);
  if (several_targets)
    p.multi("--target-map", "MAP.json",
            "humanoid map override for the targets: once for all, or once per --target", &targets);
  else
    p.multi("--target-map", "MAP.json", "humanoid map override for the target", &targets);
}

std::string MapFlags::target(size_t i, size_t n) const {
  if (targets.empty()) return {};
  if (targets.size() == 1) return targets.front();
  if (targets.size() != n)
    throw UsageError("--target-map is given " + std::to_string(targets.size()) + " times for " +
                     std::to_string(n) +
                     " targets: give it once (for every target) or once per "
                     "target");
  return targets[i];
}

float checked_bvh_scale(double scale) {
  if (!std::isfinite(scale) || scale < 0)
    throw UsageError("--bvh-scale must be a positive number of metres per BVH unit");
  return float(scale);
}

float SettingsFlags::bvh_scale_checked() const {
  return checked_bvh_scale(bvh_scale);
}

RetargetSettings SettingsFlags::apply(RetargetSettings s) const {
  try {
    if (!method.empty()) s.method = parse_method(method);
  } catch (const Error& e) {
    throw UsageError(e.what());
  }
  auto set = [](double v, double& out) {
    if (!std::isnan(v)) out = v;
  };
  set(lambda, s.weights.lambda);
  set(beta, s.weights.beta);
  set(gamma, s.weights.gamma);
  set(omega, s.weights.omega);
  set(rho, s.weights.rho);
  set(sigma, s.weights.sigma);
  set(root_pull, s.weights.root_pull);
  set(root_weight, s.weights.root_weight);
  set(torso_weight, s.weights.torso_weight);
  set(geodesic_strength, s.weights.geodesic_strength);
  set(step, s.step);
  set(root_step, s.root_step);
  set(fps, s.fps);
  auto on_off = [](const std::string& value, const char* flag, bool& out) {
    if (value.empty()) return;
    if (value != "on" && value != "off")
      throw UsageError(std::string(flag) + " takes on or off, got '" + value + "'");
    out = value == "on";
  };
  on_off(geodesic, "--geodesic", s.weights.geodesic);
  on_off(foot_anchor, "--foot-anchor", s.weights.foot_anchor);
  if (iters != -1) s.iterations = iters;
  if (redetect != INT_MIN) {
    if (redetect < 0)
      throw UsageError("--redetect must not be negative, got " + std::to_string(redetect));
    s.redetect = redetect;
  }
  if (!weights.empty()) s.network_weights = weights;
  try {
    validate(s);
  } catch (const Error& e) {
    throw UsageError(e.what());
  }
  return s;
}

void apply_setting(RetargetSettings& s, const std::string& kv) {
  auto eq = kv.find('=');
  if (eq == std::string::npos) throw UsageError("--set expects key=value, got '" + kv + "'");
  std::string key = kv.substr(0, eq), value = kv.substr(eq + 1);
  SettingsFlags f;
  auto number = [&](double& out) {
    try {
      size_t used = 0;
      out = std::stod(value, &used);
      if (used != value.size() || !std::isfinite(out)) throw std::invalid_argument(value);
    } catch (const std::exception&) {
      throw UsageError("setting " + key + " expects a finite number, got '" + value + "'");
    }
  };
  if (key == "method")
    f.method = value;
  else if (key == "lambda")
    number(f.lambda);
  else if (key == "beta")
    number(f.beta);
  else if (key == "gamma")
    number(f.gamma);
  else if (key == "omega")
    number(f.omega);
  else if (key == "rho")
    number(f.rho);
  else if (key == "sigma")
    number(f.sigma);
  else if (key == "root_pull")
    number(f.root_pull);
  else if (key == "root_weight")
    number(f.root_weight);
  else if (key == "torso_weight")
    number(f.torso_weight);
  else if (key == "geodesic")
    f.geodesic = value;
  else if (key == "foot_anchor")
    f.foot_anchor = value;
  else if (key == "geodesic_strength")
    number(f.geodesic_strength);
  else if (key == "step")
    number(f.step);
  else if (key == "root_step")
    number(f.root_step);
  else if (key == "fps")
    number(f.fps);
  else if (key == "iters") {
    double d;
    number(d);
    f.iters = int(d);
  } else if (key == "redetect") {
    double d;
    number(d);
    if (d != std::floor(d) || d < 0 || d > 1e6)
      throw UsageError("setting redetect expects a whole number of steps (0: the default), got '" +
                       value + "'");
    f.redetect = int(d);
  } else
    throw UsageError("unknown setting '" + key + "' (" + kSettingKeys + ")");
  s = f.apply(s);
}

nlohmann::json settings_to_json(const RetargetSettings& s) {
  return {{"method", method_name(s.method)},
          {"lambda", s.weights.lambda},
          {"beta", s.weights.beta},
          {"gamma", s.weights.gamma},
          {"omega", s.weights.omega},
          {"rho", s.weights.rho},
          {"sigma", s.weights.sigma},
          {"root_pull", s.weights.root_pull},
          {"root_weight", s.weights.root_weight},
          {"torso_weight", s.weights.torso_weight},
          {"geodesic", s.weights.geodesic},
          {"geodesic_strength", s.weights.geodesic_strength},
          {"foot_anchor", s.weights.foot_anchor},
          {"iters", s.iterations},
          {"step", s.step},
          {"step_used", step_of(s)},
          {"root_step", s.root_step},
          {"root_step_used", root_step_of(s)},
          {"redetect", s.redetect},
          {"redetect_used", redetect_of(s)},
          {"fps", s.fps},
          {"weights", s.network_weights}};
}

Motion motion_for_skeleton(const Skeleton& s, const Skeleton& from, const Motion& m,
                           const std::string& file) {
  return bind_motion(s, from, m, file, MissingJoints::Refuse);
}

Asset load_asset_noting(const std::string& file, std::vector<std::string>& warnings,
                        float bvh_scale) {
  LoadOptions opt;
  opt.bvh_scale = bvh_scale;
  Asset a = load_asset(file, opt);
  for (const std::string& w : a.warnings)
    warnings.push_back(file + ": " + w);
  return a;
}

LoadedInputs load_inputs(const std::string& source, const std::string& motion,
                         const std::string& clip, const std::string& target, float bvh_scale) {
  if (source.empty()) throw UsageError("--source is required");
  if (target.empty()) throw UsageError("--target is required");
  LoadedInputs in;
  in.source = load_asset_noting(source, in.warnings, bvh_scale);
  in.target = load_asset_noting(target, in.warnings, bvh_scale);
  if (!motion.empty()) {
    Asset m = load_asset_noting(motion, in.warnings, bvh_scale);
    const Motion& clipm = select_clip(m, clip);
    in.motion =
        motion_for_skeleton(in.source.character.skeleton, m.character.skeleton, clipm, motion);
    in.motion_label = motion + (clipm.name.empty() ? "" : " [" + clipm.name + "]");
  } else {
    in.motion = select_clip(in.source, clip);
    in.motion_label = source + " [" + in.motion.name + "]";
  }
  return in;
}

Motion load_reference(const Skeleton& target, const std::string& file) {
  Asset a = load_asset(file);
  if (a.clips.empty()) throw Error(file, "holds no motion (the reference must be a clip)");
  return motion_for_skeleton(target, a.character.skeleton, a.clips.front(), file);
}

} // namespace tactile::cli
