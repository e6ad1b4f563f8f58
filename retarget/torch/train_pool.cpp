#include "retarget/torch/train_pool.h"

#include "engine/core/error.h"
#include "engine/generator/character.h"
#include "engine/generator/motions.h"
#include "engine/humanoid/humanoid.h"
#include "engine/io/io.h"

#include <array>
#include <cmath>
#include <filesystem>
#include <map>

namespace tactile {

namespace {

constexpr float kPi = 3.14159265f;
float deg(float d) {
  return d * kPi / 180.0f;
}

float uniform(std::mt19937_64& rng, float a, float b) {
  return std::uniform_real_distribution<float>(a, b)(rng);
}

// A key pose: axis-angle (radians, in the joint's rest frame) per canonical joint.
using KeyPose = std::map<int, Vec3>;

Vec3 mirror(const Vec3& aa) {
  return Vec3(aa.x(), -aa.y(), -aa.z());
}

int mirror_joint(int c) {
  static const std::map<int, int> m = {{ci(Canon::LeftShoulder), ci(Canon::RightShoulder)},
                                       {ci(Canon::LeftArm), ci(Canon::RightArm)},
                                       {ci(Canon::LeftForeArm), ci(Canon::RightForeArm)},
                                       {ci(Canon::LeftHand), ci(Canon::RightHand)},
                                       {ci(Canon::LeftUpLeg), ci(Canon::RightUpLeg)},
                                       {ci(Canon::LeftLeg), ci(Canon::RightLeg)}};
  for (auto [a, b] : m) {
    if (c == a) return b;
    if (c == b) return a;
  }
  return c;
}

// Sets one arm: the upper arm lowered by `down` (about Z) from the T-pose, then swung forward
// by `forward` (about the vertical), the elbow flexed forward (towards the midline) by `elbow`.
// Angles are given for the left arm and mirrored for the right.
void arm(KeyPose& k, bool left, float down, float forward, float elbow) {
  Quat q = Quat(Eigen::AngleAxisf(-forward, Vec3::UnitY())) *
           Quat(Eigen::AngleAxisf(-down, Vec3::UnitZ()));
  Eigen::AngleAxisf aa(q);
  Vec3 a = aa.angle() * aa.axis();
  Vec3 e(0, -elbow, 0);
  int ja = ci(Canon::LeftArm), jf = ci(Canon::LeftForeArm);
  if (left) {
    k[ja] = a;
    k[jf] = e;
  } else {
    k[mirror_joint(ja)] = mirror(a);
    k[mirror_joint(jf)] = mirror(e);
  }
}

KeyPose relaxed(std::mt19937_64& rng) {
  KeyPose k;
  float d = deg(uniform(rng, 65, 80));
  arm(k, true, d, deg(uniform(rng, 0, 10)), deg(uniform(rng, 5, 20)));
  arm(k, false, d, deg(uniform(rng, 0, 10)), deg(uniform(rng, 5, 20)));
  return k;
}

// The contact key poses (left-handed versions; `side` 0 left, 1 right, 2 both).
KeyPose contact_pose(int kind, int side, std::mt19937_64& rng) {
  KeyPose k = relaxed(rng);
  auto j = [&](float a, float b) { return deg(uniform(rng, a, b)); };
  auto both = [&](float d, float f, float e) {
    if (side != 1) arm(k, true, d, f, e);
    if (side != 0) arm(k, false, d, f, e);
  };
  switch (kind) {
  case 0:
    both(j(55, 75), j(25, 45), j(95, 120));
    break; // hand(s) on the belly
  case 1:
    both(j(20, 40), j(45, 70), j(110, 135));
    break; // hand(s) on the chest
  case 2:
    both(j(-45, -25), j(20, 40), j(125, 145));
    break; // hand(s) on the head
  case 3:  // clap (both hands meet)
    arm(k, true, j(10, 30), j(100, 115), j(10, 30));
    arm(k, false, j(10, 30), j(100, 115), j(10, 30));
    break;
  case 4:
    both(j(55, 70), j(-25, -5), j(80, 105));
    break; // hands on the hips
  case 5:  // arms crossed
    arm(k, true, j(45, 65), j(65, 85), j(105, 125));
    arm(k, false, j(50, 70), j(65, 85), j(100, 120));
    break;
  default: { // reach across to the other arm
    arm(k, true, j(40, 60), j(80, 100), j(60, 90));
    break;
  }
  }
  // A little spine bend and head turn.
  k[ci(Canon::Spine1)] = Vec3(j(-5, 12), j(-10, 10), j(-5, 5));
  k[ci(Canon::Head)] = Vec3(j(-10, 15), j(-25, 25), 0);
  return k;
}

float ease(float x) {
  return x * x * (3 - 2 * x);
}

} // namespace

gen::BodyParams random_body_params(std::mt19937_64& rng) {
  gen::BodyParams p;
  p.name = "custom";
  const bool child = uniform(rng, 0, 1) < 0.16f;
  p.height = child ? uniform(rng, 1.1f, 1.45f) : uniform(rng, 1.5f, 2.0f);
  float bulk = std::exp(uniform(rng, std::log(0.72f), std::log(1.65f)));
  auto g = [&](float k) { return std::clamp(bulk * k * uniform(rng, 0.9f, 1.1f), 0.6f, 2.0f); };
  p.leg_ratio = child ? uniform(rng, 0.82f, 0.95f) : uniform(rng, 0.9f, 1.1f);
  p.torso_ratio = uniform(rng, 0.9f, 1.1f);
  p.arm_ratio = uniform(rng, 0.88f, 1.2f);
  p.neck_ratio = uniform(rng, 0.8f, 1.15f);
  p.neck_girth = g(1.0f);
  p.chest_girth = g(1.0f);
  p.belly_girth = std::clamp(g(1.0f) * std::pow(bulk, 0.35f), 0.6f, 2.2f);
  p.hip_girth = g(1.0f);
  p.upper_arm_girth = g(1.0f);
  p.forearm_girth = g(0.95f);
  p.thigh_girth = g(1.0f);
  p.calf_girth = g(0.95f);
  p.hand_size = uniform(rng, 0.88f, 1.15f);
  p.head_size = child ? uniform(rng, 1.15f, 1.4f) : uniform(rng, 0.9f, 1.15f);
  p.validate();
  return p;
}

std::vector<Motion> procedural_motions(const Character& c, std::mt19937_64& rng, float seconds) {
  const Skeleton& s = c.skeleton;
  std::array<int, kCanonCount> joint;
  for (int k = 0; k < kCanonCount; ++k) {
    joint[k] = s.find(kCanonName[k]);
    if (joint[k] < 0)
      throw Error(c.source_path,
                  std::string("procedural motions need the canonical joint ") + kCanonName[k]);
  }
  const float fps = 30;
  const int frames = std::max(8, int(std::lround(seconds * fps)));
  const int kinds = 7;
  std::vector<Motion> out;
  for (int kind = 0; kind < kinds; ++kind) {
    int side = (kind == 3 || kind == 5 || kind == 6)
                   ? 0
                   : int(std::uniform_int_distribution<int>(0, 2)(rng));
    // Keys: relaxed -> contact (hold) -> relaxed or a second contact.
    std::vector<std::pair<float, KeyPose>> keys;
    float t_in = uniform(rng, 0.15f, 0.3f), t_hold = uniform(rng, 0.45f, 0.6f);
    float t_out = uniform(rng, 0.7f, 0.85f);
    KeyPose a = relaxed(rng), b = contact_pose(kind, side, rng);
    KeyPose b2 = b;
    for (auto& [j, v] : b2)
      v *= uniform(rng, 0.93f, 1.07f); // drift while holding
    KeyPose e =
        uniform(rng, 0, 1) < 0.5f ? relaxed(rng) : contact_pose((kind + 3) % kinds, side, rng);
    keys = {{0, a}, {t_in, b}, {t_hold, b2}, {t_out, e}, {1.0f, e}};
    Motion m = Motion::rest_pose(s, frames, fps);
    m.name = "procedural-" + std::to_string(kind);
    const float sway = uniform(rng, 0.0f, 0.02f) * c.height();
    for (int f = 0; f < frames; ++f) {
      float u = float(f) / float(frames - 1);
      size_t i = 0;
      while (i + 2 < keys.size() && u > keys[i + 1].first)
        ++i;
      float span = std::max(1e-6f, keys[i + 1].first - keys[i].first);
      float w = ease(std::clamp((u - keys[i].first) / span, 0.0f, 1.0f));
      std::map<int, Vec3> pose;
      for (const auto& [j, v] : keys[i].second)
        pose[j] = (1 - w) * v;
      for (const auto& [j, v] : keys[i + 1].second)
        pose[j] += w * v;
      for (const auto& [j, v] : pose) {
        float ang = v.norm();
        Quat q = ang > 1e-8f ? Quat(Eigen::AngleAxisf(ang, v / ang)) : Quat::Identity();
        m.rotation(f, joint[j]) = (s.rest[joint[j]].rotation * q).normalized();
      }
      m.translation(f, joint[ci(Canon::Hips)]) =
          s.rest[joint[ci(Canon::Hips)]].translation +
          Vec3(sway * std::sin(2 * kPi * u), 0, 0.5f * sway * std::sin(4 * kPi * u));
    }
    out.push_back(std::move(m));
  }
  return out;
}

namespace {

Character generate(std::mt19937_64& rng, int vertices, const std::string& label) {
  gen::CharacterOptions o;
  o.vertices = vertices;
  Character c = gen::make_character(random_body_params(rng), o);
  c.name = label;
  c.source_path = "generated:" + label;
  return c;
}

} // namespace

const std::vector<HeldOutClip>& held_out_shared_clips() {
  static const std::vector<HeldOutClip> clips = {
      {"characters/gdquest_mannequiny/mannequiny-0.3.0.glb", "idle"},
      {"characters/gdquest_mannequiny/mannequiny-0.3.0.glb", "fight_kick"},
      {"characters/gdquest_mannequiny/mannequiny-0.3.0.glb", "run"},
      {"characters/kaykit_adventurers/Rig_Medium_MovementBasic.glb", "Walking_A"},
      {"characters/kaykit_adventurers/Rig_Medium_MovementBasic.glb", "Running_A"},
      {"characters/kaykit_adventurers/Rig_Medium_General.glb", "Idle_A"},
      {"characters/kaykit_adventurers/Rig_Medium_General.glb", "Interact"},
      {"characters/kaykit_adventurers/Rig_Medium_General.glb", "PickUp"},
      {"characters/quaternius_rpg_monk/Monk.gltf", "Idle"},
      {"characters/quaternius_rpg_monk/Monk.gltf", "PickUp"},
      {"characters/quaternius_rpg_monk/Monk.gltf", "Walk"},
      {"characters/cesium_man/CesiumMan.glb", "*"}};
  return clips;
}

bool is_held_out_clip(const std::string& file, const std::string& clip) {
  for (const HeldOutClip& h : held_out_shared_clips())
    if (file == h.file && (std::string(h.clip) == "*" || clip == h.clip)) return true;
  return false;
}

TrainPool build_train_pool(const PoolOptions& o, const ProgressFn& progress) {
  TrainPool pool;
  std::mt19937_64 rng(o.seed);
  const int gen_total = o.generated_targets + o.generated_sources;
  int done = 0;
  auto tick = [&](const std::string& what, int total) {
    report_progress(progress, total ? 0.8 * double(done++) / total : 0.8, what);
  };
  for (int i = 0; i < o.generated_targets; ++i) {
    tick("generating target " + std::to_string(i + 1), gen_total);
    std::string label = "gen-target-" + std::to_string(i);
    pool.targets.push_back({label, generate(rng, o.vertices, label)});
  }
  for (int i = 0; i < o.generated_sources; ++i) {
    tick("generating source " + std::to_string(i + 1), gen_total);
    std::string label = "gen-source-" + std::to_string(i);
    TrainSource s;
    s.label = label;
    s.character = generate(rng, o.vertices, label);
    if (o.authored_motions)
      for (const std::string& name : gen::motion_names()) {
        try {
          s.motions.push_back(gen::make_motion(s.character, name).motion);
        } catch (const Error& e) {
          pool.notes.push_back(label + ": " + name + " skipped (" + e.what() + ")");
        }
      }
    for (Motion& m : procedural_motions(s.character, rng))
      s.motions.push_back(std::move(m));
    s.weight = 2.0; // contact-rich
    pool.sources.push_back(std::move(s));
  }
  pool.notes.push_back(std::to_string(o.generated_targets) + " generated targets and " +
                       std::to_string(o.generated_sources) + " generated sources with " +
                       (o.authored_motions ? "the generator's motions and " : "") +
                       "procedural contact motions, " + std::to_string(o.vertices) +
                       " vertices each");
  if (!o.shared) return pool;
  namespace fs = std::filesystem;
  const fs::path root(o.shared_dir);
  if (!fs::exists(root / "SOURCES.md")) {
    pool.notes.push_back("shared data not found at " + o.shared_dir + ": skipped");
    return pool;
  }
  report_progress(progress, 0.8, "loading shared characters");
  struct SharedFile {
    const char* path;
    bool target;
  };
  const SharedFile files[] = {{"characters/gdquest_mannequiny/mannequiny-0.3.0.glb", true},
                              {"characters/kaykit_adventurers/Barbarian.glb", true},
                              {"characters/kaykit_adventurers/Rig_Medium_MovementBasic.glb", false},
                              {"characters/kaykit_adventurers/Rig_Medium_General.glb", false},
                              {"characters/quaternius_rpg_monk/Monk.gltf", true},
                              {"characters/cesium_man/CesiumMan.glb", true},
                              {"characters/male_base_mesh/male_base_mesh.glb", true}};
  for (const SharedFile& f : files) {
    std::string path = (root / f.path).string();
    if (!fs::exists(path)) {
      pool.notes.push_back(std::string(f.path) + ": missing, skipped");
      continue;
    }
    Asset a = load_asset(path);
    std::string label = fs::path(f.path).stem().string();
    std::vector<Motion> clips;
    int held = 0;
    for (const Motion& m : a.clips) {
      // Spawn clips scale the rig to zero; single-key poses are not motions.
      if (m.frames < 8 || m.name.find("Spawn") != std::string::npos) continue;
      if (is_held_out_clip(f.path, m.name)) {
        ++held;
        continue;
      }
      clips.push_back(m);
    }
    if (!clips.empty()) pool.sources.push_back({label, a.character, clips, 1.0});
    if (f.target) pool.targets.push_back({label, a.character});
    pool.notes.push_back(std::string(f.path) + ": " + std::to_string(clips.size()) + " clips" +
                         (held ? " (" + std::to_string(held) + " held out for evaluation)" : "") +
                         (f.target ? ", target" : ""));
  }
  // The CMU training corpus (CC_Base BVH skeleton; no mesh, so foot contacts only).
  const fs::path cmu = root / "motions/cmu-train";
  int bvh = 0;
  if (o.cmu_train && fs::exists(cmu)) {
    std::vector<fs::path> paths;
    for (const auto& e : fs::directory_iterator(cmu))
      if (e.path().extension() == ".bvh") paths.push_back(e.path());
    std::sort(paths.begin(), paths.end());
    for (size_t i = 0; i < paths.size(); ++i) {
      report_progress(progress, 0.8 + 0.2 * double(i) / paths.size(), "loading cmu-train");
      Asset a = load_asset(paths[i].string());
      if (a.clips.empty()) continue;
      TrainSource s;
      s.label = paths[i].stem().string();
      s.character = a.character;
      s.motions = {a.clips.front()};
      s.weight = 1.0;
      pool.sources.push_back(std::move(s));
      ++bvh;
    }
  }
  pool.notes.push_back("motions/cmu-train: " + std::to_string(bvh) +
                       " BVH clips (no source mesh: foot contacts only)");
  report_progress(progress, 1.0, "pool ready");
  return pool;
}

TrainPool tiny_train_pool(uint64_t seed, const ProgressFn& progress) {
  PoolOptions o;
  o.generated_targets = 2;
  o.generated_sources = 1;
  o.vertices = 800;
  o.shared = false;
  o.authored_motions = false;
  o.seed = seed;
  return build_train_pool(o, progress);
}

} // namespace tactile
