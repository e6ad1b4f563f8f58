// PenetrationEnergy: collision detection + geodesic weights + cone-field E_int per frame.
#include "engine/core/error.h"
#include "retarget/penetration/cone_field.h"

#include <string>

namespace tactile {

namespace {

void check_settings(const PenetrationEnergy::Settings& s) {
  if (!(s.sigma > 0) || !std::isfinite(s.sigma))
    throw Error("penetration energy: sigma must be > 0, got " + std::to_string(s.sigma));
  if (!(s.weighting.strength >= 0.0f && s.weighting.strength <= 1.0f))
    throw Error("penetration energy: weight strength must be in [0, 1], got " +
                std::to_string(s.weighting.strength));
}

bool needs_table(const PenetrationEnergy::Settings& s) {
  return s.weighting.geodesic && s.weighting.strength > 0.0f;
}

} // namespace

PenetrationEnergy::PenetrationEnergy(const Mesh& reference, const Settings& settings,
                                     const ProgressFn& progress)
    : PenetrationEnergy(reference, settings, PairRule{}, progress) {}

PenetrationEnergy::PenetrationEnergy(const Mesh& reference, const Settings& settings, PairRule rule,
                                     const ProgressFn& progress)
    : settings_(settings), reference_(reference.positions), triangles_(reference.triangles),
      detector_(reference.positions, reference.triangles, std::move(rule.triangle_groups),
                std::move(rule.filter)) {
  check_settings(settings_);
  if (rule.ignore_reference_intersections) {
    detector_.update(reference_);
    detector_.intersecting(reference_pairs_);
    detector_.set_excluded_pairs(reference_pairs_);
  }
  if (needs_table(settings_)) table_ = GeodesicTable(reference, settings_.geodesic, progress);
}

void PenetrationEnergy::set_settings(const Settings& settings) {
  check_settings(settings);
  const bool rebuild =
      needs_table(settings) &&
      (table_.empty() || settings.geodesic.landmarks != settings_.geodesic.landmarks);
  settings_ = settings;
  if (rebuild) table_ = GeodesicTable(reference_, triangles_, settings_.geodesic);
}

PenetrationEnergy::Frame PenetrationEnergy::evaluate(const float* positions, float* gradient) {
  Frame frame;
  detector_.update(positions);
  detector_.intersecting(frame.pairs);
  penetration_weights(table_, triangles_, frame.pairs, settings_.weighting, frame.weights);
  std::vector<uint32_t> flat(frame.pairs.size() * 2);
  for (size_t p = 0; p < frame.pairs.size(); ++p) {
    flat[2 * p] = frame.pairs[p].first;
    flat[2 * p + 1] = frame.pairs[p].second;
  }
  ConeFieldInput in;
  in.positions = positions;
  in.vertex_count = int(reference_.size());
  in.triangles = triangles_.empty() ? nullptr : triangles_[0].data();
  in.triangle_count = int(triangles_.size());
  in.pairs = flat.data();
  in.weights = frame.weights.data();
  in.pair_count = int(frame.pairs.size());
  in.sigma = settings_.sigma;
  frame.pair_energy.resize(frame.pairs.size());
  frame.energy = cone_field_energy(in, gradient, frame.pair_energy.data());
  return frame;
}

} // namespace tactile
