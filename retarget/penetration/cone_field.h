// E_int, the interpenetration term of Eq. 4 of the paper, with the cone distance field of
// Tzionas et al. exactly as written in DESIGN.md, its analytic gradient, and the geodesic pair
// weights of Eq. 5.
//
// Cone field of a triangle f (unit normal n = normalize((v1-v0) x (v2-v0)), circumcentre c,
// circumradius R) at a point x, for sigma > 0:
//   p = x - c, h = p.n, rho = |p - h n|, Phi = rho / (R (1 - h/sigma))
//   Upsilon(h) = -h + 1 - sigma                                             h <= -sigma
//              = -(1-2 sigma)/(4 sigma^2) h^2 - h/(2 sigma) + (3 - 2 sigma)/4   -sigma < h < sigma
//              = 0                                                          h >= sigma
//   psi_f(x)   = [Phi < 1] ((1 - Phi) Upsilon(h))^2
// Pair penalty of a colliding pair (r, i) with weight w:
//   w * ( sum_{v in f_r} psi_i(v)^2 + sum_{v in f_i} psi_r(v)^2 )
// (Eq. 4: ||-psi n||^2 = psi^2 for unit vertex normals). E_int is the sum over the pairs.
//
// The gradient is exact with respect to ALL vertex positions: the intruding points AND the
// receiving triangle's vertices (through n, c and R). Where the field is not differentiable
// (the cone axis rho = 0, a measure-zero set) the radial term's contribution is taken as 0.
// Guards, all keeping values finite: a degenerate receiver (|(v1-v0) x (v2-v0)| <= 1e-12 times
// its longest squared edge) contributes nothing; h >= sigma gives psi = 0 (Phi -> infinity there,
// and Upsilon(sigma) = 0, so this is the limit); pairs whose index is out of range throw.
//
// Interface: plain arrays (no torch types), so a LibTorch autograd Function can call it with the
// tensors' data pointers: positions V x 3 float (xyz interleaved), triangles F x 3 uint32, pairs
// P x 2 uint32 (triangle indices), weights P floats. Computation is in double; the energy is
// returned as double and the gradient is ACCUMULATED (+=) into a float V x 3 buffer.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "engine/geometry/collision.h"
#include "engine/geometry/geodesic.h"

namespace tactile {

/// Upsilon(h) of the cone field (see the file comment), and its derivative when d != nullptr.
double cone_upsilon(double h, double sigma, double* d = nullptr);

/// psi_f(x) for the triangle (t0, t1, t2) at point x (0 for a degenerate triangle).
double cone_psi(const double* t0, const double* t1, const double* t2, const double* x,
                double sigma);

/// Inputs of cone_field_energy, all borrowed (caller owns every buffer).
struct ConeFieldInput {
  const float* positions = nullptr; ///< vertex_count x 3
  int vertex_count = 0;
  const uint32_t* triangles = nullptr; ///< triangle_count x 3 vertex indices
  int triangle_count = 0;
  const uint32_t* pairs = nullptr; ///< pair_count x 2 triangle indices (order irrelevant)
  const float* weights = nullptr;  ///< pair_count weights, or nullptr for all 1
  int pair_count = 0;
  double sigma = 0.5; ///< cone height parameter (> 0), position units
};

/// E_int = sum over pairs of the pair penalty (file comment). When `gradient` is not null,
/// dE/dpositions is ADDED to it (vertex_count x 3 floats). When `pair_energy` is not null it
/// receives each pair's weighted penalty (pair_count doubles). Deterministic (the same result
/// whatever the thread split); uses both cores for large pair lists.
/// Throws tactile::Error on sigma <= 0, a null required pointer, or an index out of range.
double cone_field_energy(const ConeFieldInput& in, float* gradient = nullptr,
                         double* pair_energy = nullptr);

/// How the pair weights of Eq. 5 are applied.
struct PenetrationWeighting {
  bool geodesic = true;  ///< off: every weight is 1
  float strength = 1.0f; ///< s in [0, 1]: w = (1 - s) + s * w_geodesic (s = 0: uniform 1)
};

/// Pair weights for `pairs` (triangle index pairs): w = (1 - s) + s * table.triangle_weight()
/// with geodesic weighting on, else 1. `table` may be empty only when geodesic is off or s = 0.
/// Throws tactile::Error on s outside [0, 1], an empty table when needed, or a bad index.
void penetration_weights(const GeodesicTable& table,
                         std::span<const std::array<uint32_t, 3>> triangles,
                         std::span<const TrianglePair> pairs, const PenetrationWeighting& weighting,
                         std::vector<float>& out);

/// The whole per-frame term for one character: collision detection on the posed vertices,
/// weights, and E_int with its gradient. Built once per topology (reference pose);
/// evaluate() once per frame. Not thread-safe (one instance per thread).
class PenetrationEnergy {
public:
  struct Settings {
    double sigma = 0.5;             ///< cone parameter, position units
    PenetrationWeighting weighting; ///< geodesic weights on/off and strength
    GeodesicTableOptions geodesic;  ///< landmark count for the table
  };
  /// Which colliding pairs count, beyond "not sharing a vertex" (default: every pair).
  struct PairRule {
    std::vector<int> triangle_groups;  ///< one group per triangle, or empty (all in group 0)
    std::optional<GroupFilter> filter; ///< group pairs tested (default: all)
    /// Drop the pairs that already intersect in the reference mesh (under the filter): they are
    /// not penetrations a motion causes (overlapping mesh pieces, clothing).
    bool ignore_reference_intersections = false;
  };
  /// Precomputes the collision detector and (when weighting needs it) the geodesic table on the
  /// reference mesh. Throws tactile::Error on bad input or settings.
  PenetrationEnergy(const Mesh& reference, const Settings& settings,
                    const ProgressFn& progress = {});
  /// Same, with a pair rule (see PairRule; CollisionDetector's constructor checks the groups).
  PenetrationEnergy(const Mesh& reference, const Settings& settings, PairRule rule,
                    const ProgressFn& progress = {});

  /// Result of one frame.
  struct Frame {
    double energy = 0;
    std::vector<TrianglePair> pairs; ///< colliding triangle pairs found this frame
    std::vector<float> weights;      ///< their weights
    std::vector<double> pair_energy; ///< each pair's weighted penalty (sums to energy)
  };
  /// Detects collisions on `positions` (vertex_count x 3 floats), evaluates E_int and, when
  /// `gradient` is not null, adds dE/dpositions to it (vertex_count x 3). The pairs are held
  /// fixed for the gradient (they are piecewise constant in the positions).
  Frame evaluate(const float* positions, float* gradient = nullptr);

  /// Changes sigma and weighting (strength, on/off) without rebuilding anything but, if newly
  /// needed, the geodesic table.
  void set_settings(const Settings& settings);
  const Settings& settings() const { return settings_; }
  const GeodesicTable& geodesic() const { return table_; }
  CollisionDetector& detector() { return detector_; }
  /// Pairs intersecting in the reference mesh that evaluate() drops (0 unless the rule asks).
  int reference_intersection_count() const { return int(reference_pairs_.size()); }

private:
  Settings settings_;
  std::vector<Vec3> reference_;
  std::vector<std::array<uint32_t, 3>> triangles_;
  CollisionDetector detector_;
  GeodesicTable table_;
  std::vector<TrianglePair> reference_pairs_; ///< excluded from the detector's queries
};

} // namespace tactile
