#include "app/bench.h"

#include <algorithm>
#include <chrono>
#include <ctime>

namespace tactile::bench {

void Report::add(const std::string& name, double value, const std::string& unit,
                 const std::string& description) {
  for (auto& f : figures_)
    if (f.name == name) {
      f = {name, unit, description, value};
      return;
    }
  figures_.push_back({name, unit, description, value});
}

std::vector<Area>& areas() {
  static std::vector<Area> a;
  return a;
}

AreaRegistrar::AreaRegistrar(std::string name, std::string summary, AreaFn run) {
  areas().push_back({std::move(name), std::move(summary), std::move(run)});
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double process_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) * 1e3 + double(t.tv_nsec) * 1e-6;
}

double wall_ms() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

} // namespace tactile::bench
