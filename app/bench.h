// `tactile bench AREA`: a tiny registry of benchmark areas. Each area lives in its own file
// (app/bench_<area>.cpp) and registers itself, so adding one needs no edit elsewhere:
//
//   #include "app/bench.h"
//   static void bench_geometry(const tactile::bench::Options& o, tactile::bench::Report& r) {
//     r.add("bvh_build_ms", tactile::bench::median_ms(o.runs, [&] { /* work */ }), "ms",
//           "Embree BVH build on the largest shared mesh");
//   }
//   TACTILE_BENCH_AREA("geometry", "collision and geodesics", bench_geometry);
//
// `tactile bench AREA` prints the figures as a table; `--json` prints one JSON object
// {"area": ..., "runs": ..., "figures": {name: value}, "units": {name: unit},
//  "descriptions": {name: text}, "notes": [...]}. Speed lives here, never in timed test asserts.
#pragma once

#include "app/cli.h"

#include <chrono>
#include <functional>
#include <string>
#include <vector>

namespace tactile::bench {

struct Options {
  int runs = 5;       ///< repetitions per measurement (report medians)
  bool quick = false; ///< smaller inputs, for smoke tests of the benchmark itself
  std::string data;   ///< shared data folder ($TACTILE_DATA or the build-time folder)
};

struct Figure {
  std::string name, unit, description;
  double value = 0;
};

class Report {
public:
  /// Adds a named figure (names are unique within an area; a repeated name replaces).
  void add(const std::string& name, double value, const std::string& unit,
           const std::string& description = {});
  /// A free-text line (what was measured on which file, skipped inputs, ...).
  void note(const std::string& text) { notes_.push_back(text); }
  const std::vector<Figure>& figures() const { return figures_; }
  const std::vector<std::string>& notes() const { return notes_; }

private:
  std::vector<Figure> figures_;
  std::vector<std::string> notes_;
};

using AreaFn = std::function<void(const Options&, Report&)>;
struct Area {
  std::string name, summary;
  AreaFn run;
};
std::vector<Area>& areas();
struct AreaRegistrar {
  AreaRegistrar(std::string name, std::string summary, AreaFn run);
};
#define TACTILE_BENCH_AREA(name, summary, fn)                                                      \
  static ::tactile::bench::AreaRegistrar TACTILE_CAT(tactile_bench_area_, __LINE__)(name, summary, \
                                                                                    fn)

/// Median of the values (0 for none).
double median(std::vector<double> v);
/// CPU time of the whole process (all threads) in milliseconds, for figures beside wall times.
double process_cpu_ms();
/// Wall-clock time in milliseconds from an arbitrary origin (steady clock).
double wall_ms();
/// Runs f `runs` times (at least once) and returns the median wall time in milliseconds.
template <class F> double median_ms(int runs, F&& f) {
  std::vector<double> t;
  for (int i = 0; i < std::max(1, runs); ++i) {
    const auto a = std::chrono::steady_clock::now();
    f();
    const auto b = std::chrono::steady_clock::now();
    t.push_back(std::chrono::duration<double, std::milli>(b - a).count());
  }
  return median(t);
}

} // namespace tactile::bench
