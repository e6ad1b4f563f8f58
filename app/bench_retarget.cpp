// `tactile bench retarget`: frames/s of each method (copy, copy-ik, optimize, and network,
// network+eso when the bundled weights exist) on a 10k-vertex target (a generated `average`
// source performing the generated hands-on-hips motion, onto a generated `bulky` target), plus
// the one-off precompute of the Retargeter (contacts, correspondence).
#include "app/bench.h"
#include "engine/generator/body_params.h"
#include "engine/generator/character.h"
#include "engine/generator/motions.h"
#include "retarget/pipeline/retargeter.h"
#include "retarget/torch/network.h"

#include <chrono>
#include <filesystem>

namespace tactile::bench {
namespace {

double seconds_of(const std::function<void()>& fn) {
  auto t0 = std::chrono::steady_clock::now();
  fn();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void bench_retarget(const Options& o, Report& r) {
  gen::CharacterOptions co;
  co.vertices = o.quick ? 4000 : 10000;
  Character source = gen::make_character(gen::body_preset("average"), co);
  source.source_path = "generated average";
  Character target = gen::make_character(gen::body_preset("bulky"), co);
  target.source_path = "generated bulky";
  gen::AuthoredMotion m = gen::make_motion(source, "hands-on-hips");
  Motion motion = m.motion;
  if (o.quick && motion.frames > 20) {
    motion.frames = 20;
    motion.rotations.resize(size_t(20) * motion.joints);
    motion.translations.resize(size_t(20) * motion.joints);
    if (!motion.scales.empty()) motion.scales.resize(size_t(20) * motion.joints);
  }
  r.note("source: generated average, " + std::to_string(source.mesh.vertex_count()) +
         " vertices, motion hands-on-hips, " + std::to_string(motion.frames) + " frames");
  r.note("target: generated bulky, " + std::to_string(target.mesh.vertex_count()) + " vertices");

  std::unique_ptr<Retargeter> rt;
  double prep = seconds_of([&] { rt = std::make_unique<Retargeter>(source, motion, target); });
  r.add("precompute_s", prep, "s", "Retargeter set-up: maps, rigs, contacts, correspondence");

  RunOptions ro;
  ro.metrics = false;
  ro.penetrating = false;
  std::vector<Method> methods = {Method::Copy, Method::CopyIk, Method::Optimize};
  if (std::filesystem::exists(default_network_weights()))
    methods.insert(methods.end(), {Method::Network, Method::NetworkEso});
  else
    r.note("no bundled network weights (" + default_network_weights() +
           "): network methods skipped");
  // optimize and network+eso also through LibTorch autograd of the op-based E_full (what the
  // fused energy and ESO's plain steps replaced).
  std::vector<std::pair<Method, bool>> rows;
  for (Method method : methods) {
    rows.emplace_back(method, true);
    if (method == Method::Optimize || method == Method::NetworkEso)
      rows.emplace_back(method, false);
  }
  for (auto [method, fused] : rows) {
    RetargetSettings s;
    s.method = method;
    s.iterations = 30;
    const bool slow = method == Method::Optimize || method == Method::NetworkEso;
    int runs = slow ? std::max(1, (o.runs + 1) / 2) : o.runs;
    std::vector<double> fps;
    ro.fused_energy = fused;
    for (int i = 0; i < runs; ++i) {
      RetargetResult res = rt->run(s, {}, ro);
      fps.push_back(res.frames_per_second);
    }
    std::string name = method_name(method);
    for (auto& ch : name)
      if (ch == '-' || ch == '+') ch = '_';
    r.add(name + (fused ? "" : "_op_energy") + "_fps", median(fps), "frames/s",
          std::string(method_name(method)) + (slow ? " (30 iterations per frame)" : "") +
              (fused ? "" : ", autograd of the op-based E_full") + ", median of " +
              std::to_string(runs) + " runs");
  }
}

} // namespace

TACTILE_BENCH_AREA("retarget", "frames/s of each retargeting method on a 10k-vertex target",
                   bench_retarget);

} // namespace tactile::bench
