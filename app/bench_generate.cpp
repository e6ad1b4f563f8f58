// `tactile bench generate`: time to build each body preset at 10k and 50k vertices (plan,
// marching tetrahedra, remeshing, bone-heat weights: make_character end to end), and to author
// each motion on the bundled source character (average, 5000 vertices). Medians of the runs.
#include "app/bench.h"
#include "engine/generator/bundle.h"
#include "engine/generator/character.h"
#include "engine/generator/motions.h"

#include <algorithm>
#include <string>

namespace {

using namespace tactile;

std::string key(std::string s) {
  std::replace(s.begin(), s.end(), '-', '_');
  return s;
}

void bench_generate(const bench::Options& o, bench::Report& r) {
  const std::vector<int> sizes = o.quick ? std::vector<int>{3000} : std::vector<int>{10000, 50000};
  const std::vector<std::string> presets =
      o.quick ? std::vector<std::string>{"average"} : gen::body_preset_names();
  // 50k builds take seconds each: at most 3 runs there.
  for (int n : sizes) {
    const int runs = n >= 50000 ? std::min(o.runs, 3) : o.runs;
    for (const auto& p : presets) {
      gen::CharacterOptions co;
      co.vertices = n;
      gen::BuildReport rep;
      const double ms =
          bench::median_ms(runs, [&] { gen::make_character(gen::body_preset(p), co, &rep); });
      r.add(key(p) + "_" + std::to_string(n / 1000) + "k_ms", ms, "ms",
            "make_character('" + p + "', " + std::to_string(n) + " vertices), median of " +
                std::to_string(runs) + "; grid " + std::to_string(rep.grid_spacing * 1000) +
                " mm, " + std::to_string(rep.raw_vertices) + " raw vertices");
    }
  }
  gen::CharacterOptions co;
  co.vertices = o.quick ? 3000 : gen::kBundleSourceVertices;
  const Character c = gen::make_character(gen::body_preset("average"), co);
  const int runs = std::min(o.runs, 3);
  for (const auto& m : gen::motion_names()) {
    if (o.quick && m != "clap") continue;
    int frames = 0;
    const double ms =
        bench::median_ms(runs, [&] { frames = gen::make_motion(c, m).motion.frames; });
    r.add("motion_" + key(m) + "_ms", ms, "ms",
          "make_motion('" + m + "') on average (" + std::to_string(co.vertices) + " vertices), " +
              std::to_string(frames) + " frames, median of " + std::to_string(runs));
  }
  r.note("runs: " + std::to_string(o.runs) +
         " per 10k build, at most 3 per 50k build and per "
         "motion; single-threaded generator code (deterministic)");
}

} // namespace

TACTILE_BENCH_AREA("generate", "procedural characters (each preset at 10k/50k) and motions",
                   bench_generate);
