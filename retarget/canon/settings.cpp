#include "retarget/canon/settings.h"

#include "engine/core/error.h"

#include <cmath>
#include <cstdio>

namespace tactile {

const char* method_name(Method m) {
  switch (m) {
  case Method::Copy:
    return "copy";
  case Method::CopyIk:
    return "copy-ik";
  case Method::Optimize:
    return "optimize";
  case Method::Network:
    return "network";
  case Method::NetworkEso:
    return "network+eso";
  case Method::NetworkIk:
    return "network+ik";
  }
  return "?";
}

Method parse_method(const std::string& name) {
  for (Method m : {Method::Copy, Method::CopyIk, Method::Optimize, Method::Network,
                   Method::NetworkEso, Method::NetworkIk})
    if (name == method_name(m)) return m;
  throw Error("unknown method '" + name +
              "' (known: copy, copy-ik, optimize, network, network+eso, network+ik)");
}

RetargetSettings with_default_tuning(const RetargetSettings& s) {
  RetargetSettings d;
  d.method = s.method;
  d.fps = s.fps;
  d.network_weights = s.network_weights;
  return d;
}

void validate(const RetargetSettings& s) {
  auto check = [](const char* name, double v) {
    if (!std::isfinite(v)) throw Error(std::string(name) + " must be a finite number");
    if (v < 0)
      throw Error(std::string(name) + " must not be negative (got " + std::to_string(v) + ")");
  };
  const EnergyWeights& w = s.weights;
  check("lambda", w.lambda);
  check("beta", w.beta);
  check("gamma", w.gamma);
  check("omega", w.omega);
  check("rho", w.rho);
  check("sigma", w.sigma);
  check("geodesic strength", w.geodesic_strength);
  check("root pull", w.root_pull);
  check("root weight", w.root_weight);
  check("torso weight", w.torso_weight);
  if (w.root_pull > 1) throw Error("root pull must be within 0..1");
  check("step", s.step);
  check("root step", s.root_step);
  // optimize's Adam learning rate is radians per iteration: beyond 10 a step turns a joint
  // round several times and the pose overflows. (ESO's alpha is in code units and ESO stops at
  // its last finite iterate: any alpha is safe there.)
  if (s.step > 10 && s.method != Method::NetworkEso)
    throw Error("step must be at most 10 (network+eso takes any)");
  if (s.root_step > 10) throw Error("root step must be at most 10 (a fraction of the step)");
  check("fps", s.fps);
  if (s.fps > 1000) {
    char got[32];
    std::snprintf(got, sizeof got, "%g", s.fps);
    throw Error(std::string("fps must be at most 1000 (got ") + got + ")");
  }
  if (s.iterations > 10000) // a frame would take minutes; nothing converges slower than that
    throw Error("iterations must be at most 10000 (got " + std::to_string(s.iterations) + ")");
  if (s.redetect < 0)
    throw Error("redetect must not be negative (got " + std::to_string(s.redetect) + ")");
  if (!(w.sigma > 0)) throw Error("sigma must be positive");
  if (w.geodesic_strength > 1) throw Error("geodesic strength must be within 0..1");
  bool iterative = s.method == Method::Optimize || s.method == Method::NetworkEso;
  if (iterative && s.iterations <= 0)
    throw Error("iterations must be at least 1 for " + std::string(method_name(s.method)));
}

double default_step(Method m) {
  return m == Method::Optimize ? 0.003 : 0.1;
}

double step_of(const RetargetSettings& s) {
  return s.step > 0 ? s.step : default_step(s.method);
}

double default_root_step(Method m) {
  return m == Method::Optimize ? 0.003 : 0.03;
}

double root_step_of(const RetargetSettings& s) {
  return s.root_step > 0 ? s.root_step : default_root_step(s.method);
}

int default_redetect(Method) {
  return 10;
}

int redetect_of(const RetargetSettings& s) {
  return s.redetect > 0 ? s.redetect : default_redetect(s.method);
}

int redetect_interval(int override_every, const RetargetSettings& s) {
  const int n = override_every < 0 ? redetect_of(s) : override_every;
  return n > 0 ? n : s.iterations;
}

} // namespace tactile
