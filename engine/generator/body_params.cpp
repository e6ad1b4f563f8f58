#include "engine/generator/body_params.h"

#include "engine/core/error.h"

#include <cmath>
#include <cstdio>
#include <utility>

namespace tactile::gen {

namespace {

std::string num(float v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", double(v));
  return b;
}

void check_range(const char* what, float v, float lo, float hi, const char* unit = "") {
  if (!std::isfinite(v) || v < lo || v > hi)
    throw Error(std::string("body parameter ") + what + " = " + num(v) +
                " is out of range (expected " + num(lo) + " to " + num(hi) + unit + ")");
}

} // namespace

void BodyParams::validate() const {
  if (!std::isfinite(height) || height <= 0)
    throw Error("body parameter height = " + num(height) + " m must be positive");
  check_range("height", height, 0.3f, 3.0f, " m");
  const std::pair<const char*, float> factors[] = {{"leg-ratio", leg_ratio},
                                                   {"torso-ratio", torso_ratio},
                                                   {"arm-ratio", arm_ratio},
                                                   {"neck-ratio", neck_ratio},
                                                   {"neck-girth", neck_girth},
                                                   {"chest-girth", chest_girth},
                                                   {"belly-girth", belly_girth},
                                                   {"hip-girth", hip_girth},
                                                   {"upper-arm-girth", upper_arm_girth},
                                                   {"forearm-girth", forearm_girth},
                                                   {"thigh-girth", thigh_girth},
                                                   {"calf-girth", calf_girth}};
  for (const auto& [n, v] : factors)
    check_range(n, v, 0.3f, 3.0f);
  check_range("hand-size", hand_size, 0.5f, 2.0f);
  check_range("head-size", head_size, 0.5f, 2.0f);
}

const std::vector<std::string>& body_preset_names() {
  static const std::vector<std::string> names = {"slim", "average", "bulky", "child", "long-arms"};
  return names;
}

BodyParams body_preset(const std::string& name) {
  BodyParams p;
  p.name = name;
  if (name == "average") return p;
  if (name == "slim") {
    p.height = 1.75f;
    p.leg_ratio = 1.03f;
    p.neck_girth = 0.88f;
    p.chest_girth = 0.84f;
    p.belly_girth = 0.78f;
    p.hip_girth = 0.86f;
    p.upper_arm_girth = 0.8f;
    p.forearm_girth = 0.84f;
    p.thigh_girth = 0.82f;
    p.calf_girth = 0.86f;
    p.hand_size = 0.97f;
    return p;
  }
  if (name == "bulky") {
    p.height = 1.80f;
    p.leg_ratio = 0.97f;
    p.neck_girth = 1.3f;
    p.chest_girth = 1.32f;
    p.belly_girth = 1.6f;
    p.hip_girth = 1.32f;
    p.upper_arm_girth = 1.5f;
    p.forearm_girth = 1.35f;
    p.thigh_girth = 1.32f;
    p.calf_girth = 1.25f;
    p.hand_size = 1.08f;
    p.head_size = 1.04f;
    return p;
  }
  if (name == "child") {
    p.height = 1.30f;
    p.leg_ratio = 0.88f;
    p.torso_ratio = 0.98f;
    p.arm_ratio = 0.9f;
    p.neck_ratio = 0.8f;
    p.neck_girth = 0.95f;
    p.chest_girth = 0.95f;
    p.belly_girth = 1.0f;
    p.hip_girth = 0.92f;
    p.upper_arm_girth = 0.9f;
    p.forearm_girth = 0.92f;
    p.thigh_girth = 0.95f;
    p.calf_girth = 0.95f;
    p.hand_size = 0.95f;
    p.head_size = 1.3f;
    return p;
  }
  if (name == "long-arms") {
    p.height = 1.75f;
    p.arm_ratio = 1.25f;
    p.hand_size = 1.05f;
    return p;
  }
  std::string list;
  for (const auto& n : body_preset_names())
    list += (list.empty() ? "" : ", ") + n;
  throw Error("unknown body preset '" + name + "' (presets: " + list + ")");
}

} // namespace tactile::gen
