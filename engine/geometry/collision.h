// Triangle-triangle collision and proximity on a (posed) triangle mesh, with Embree 3.
//
// A CollisionDetector is built once per topology (triangles, optional per-triangle groups and a
// group-pair filter); each frame you hand it the posed vertex positions and ask for the pairs
// of triangles that intersect (exact test) or that come closer than a distance. Internally it
// keeps one Embree scene of RTC_GEOMETRY_TYPE_USER geometry (rtcCollide aborts on Embree's own
// triangle geometry, see TOOLCHAIN.md) whose primitives are patches of up to 8 edge-connected
// triangles, the bounds callback returning the box of the patch's triangle boxes (one primitive
// per triangle was measured ~30x more callbacks and too slow). It runs rtcCollide of the scene
// against itself; for each overlapping patch pair (and inside each patch) it keeps the triangle
// pairs whose boxes overlap, drops those sharing a vertex or whose groups are not to be
// tested, and runs an exact triangle-triangle test on the rest. Proximity queries inflate the
// boxes by half the distance and compute exact triangle-triangle distances.
//
// Collapsed triangles: a posed triangle whose area fell below 1e-4 of its reference area (its
// bone scaled to about 0, as glTF clips do to hide parts) has no surface and is left out of
// every query (a body scaled to a point would otherwise pair every triangle with every other).
//
// Nothing assumes connectivity: the separate meshes of a character (Mesh::part) are one
// triangle list here, and pairs across parts are tested like any other.
//
// Shared vertices: two triangles "share a vertex" when they reference the same vertex index or
// two indices whose REFERENCE positions coincide (glTF duplicates vertices along UV and normal
// seams; those copies are welded here, so seam neighbours are not reported as colliding).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "engine/core/model.h"

namespace tactile {

/// Which pairs of triangle groups are tested. Groups are small non-negative ints (e.g. one per
/// body part); the filter is a symmetric boolean matrix over them. A triangle whose group is
/// negative is never tested.
class GroupFilter {
public:
  /// No pair allowed, `groups` groups (0 .. groups-1).
  explicit GroupFilter(int groups = 1);
  /// Every pair of groups allowed, including a group with itself.
  static GroupFilter all(int groups);
  /// Allows (or forbids) testing group a against group b (symmetric).
  void allow(int a, int b, bool on = true);
  bool allowed(int a, int b) const {
    return a >= 0 && b >= 0 && a < groups_ && b < groups_ && bits_[size_t(a) * groups_ + b];
  }
  int groups() const { return groups_; }

private:
  int groups_;
  std::vector<uint8_t> bits_;
};

/// Two triangles (indices into the triangle list), always first < second.
struct TrianglePair {
  uint32_t first = 0, second = 0;
  friend bool operator==(const TrianglePair&, const TrianglePair&) = default;
  friend auto operator<=>(const TrianglePair&, const TrianglePair&) = default;
};

/// Two triangles closer than the query distance, with the closest points between them.
struct NearTrianglePair {
  TrianglePair pair;
  float distance = 0; ///< exact Euclidean distance between the two triangles (0 if they cross)
  Vec3 point_first;   ///< closest point on the first triangle
  Vec3 point_second;  ///< closest point on the second triangle
};

/// Two vertices closer than the query distance, from a pair of allowed triangles.
struct NearVertexPair {
  uint32_t first = 0, second = 0; ///< vertex indices; see CollisionDetector::near_vertices
  float distance = 0;
};

/// Work counts of the last query (for benchmarks and tuning).
struct CollisionStats {
  size_t patch_pairs = 0; ///< overlapping patch pairs rtcCollide reported (one order)
  size_t box_pairs = 0;   ///< triangle pairs with overlapping boxes, not sharing a vertex
  size_t exact_tests = 0; ///< of those, in allowed groups (the exact tests run)
  size_t found = 0;       ///< pairs returned
};

/// Per-topology collision state. Not copyable; movable. One detector may be queried from one
/// thread at a time (each query uses both cores internally); use one detector per thread for
/// concurrent queries.
class CollisionDetector {
public:
  /// Builds the detector for `triangles` over `reference_positions` (the bind pose; used only to
  /// weld coincident vertices for the shared-vertex skip, see the file comment).
  /// `triangle_groups`: empty (every triangle in group 0, every pair tested), or one group per
  /// triangle; `filter` says which group pairs are tested (default: all pairs of all groups).
  /// Throws tactile::Error on an index out of range, a group list of the wrong size, or an
  /// Embree failure.
  CollisionDetector(std::span<const Vec3> reference_positions,
                    std::span<const std::array<uint32_t, 3>> triangles,
                    std::vector<int> triangle_groups = {},
                    std::optional<GroupFilter> filter = std::nullopt);
  /// Convenience: the whole mesh, every pair tested.
  explicit CollisionDetector(const Mesh& mesh);
  ~CollisionDetector();
  CollisionDetector(CollisionDetector&&) noexcept;
  CollisionDetector& operator=(CollisionDetector&&) noexcept;
  CollisionDetector(const CollisionDetector&) = delete;
  CollisionDetector& operator=(const CollisionDetector&) = delete;

  int vertex_count() const;
  int triangle_count() const;
  /// Number of patches (Embree primitives: up to 8 edge-connected triangles each).
  int patch_count() const;
  /// Work counts of the last intersecting()/near_*() query.
  const CollisionStats& last_stats() const;
  /// Replaces the group filter (the groups stay).
  void set_filter(const GroupFilter& filter);
  /// Triangle pairs (any order, duplicates allowed) that no query tests or reports from now on,
  /// e.g. the pairs that intersect in the reference pose; replaces the previous set; empty
  /// clears it. Skipping them before the exact test saves its cost (a character built of
  /// overlapping pieces has thousands). Throws tactile::Error on a triangle index out of range.
  void set_excluded_pairs(std::vector<TrianglePair> pairs);
  size_t excluded_pair_count() const;

  /// Sets this frame's vertex positions (vertex_count() x 3 floats, xyz interleaved; the
  /// pointer need only stay valid during the call: positions are copied); the boxes and the
  /// BVH are rebuilt (rtcCommitScene) at the next query. Throws tactile::Error on non-finite
  /// positions.
  void update(const float* positions);
  void update(std::span<const Vec3> positions) { update(positions.data()->data()); }

  /// Pairs of triangles that intersect (exact test, touching counts), not sharing a vertex and
  /// with allowed groups, sorted. Needs a prior update(). Sorted and duplicate-free.
  std::vector<TrianglePair> intersecting() const;
  /// Same into `out` (cleared first), to reuse its storage frame after frame.
  void intersecting(std::vector<TrianglePair>& out) const;

  /// Pairs of triangles (not sharing a vertex, allowed groups) whose exact distance is
  /// < max_distance (intersecting ones included with distance 0), sorted by pair.
  /// max_distance >= 0 (throws tactile::Error otherwise).
  std::vector<NearTrianglePair> near_triangles(float max_distance) const;

  /// Vertex pairs closer than max_distance, one vertex from each triangle of an allowed near
  /// triangle pair (so two vertices of one triangle or of triangles sharing a vertex are never
  /// paired). `first` is the vertex of the triangle whose group is lower; when both triangles
  /// are in the same group, first < second. Duplicate-free, sorted by (first, second).
  std::vector<NearVertexPair> near_vertices(float max_distance) const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Exact test: do the closed triangles (a0,a1,a2) and (b0,b1,b2) share at least one point?
/// Robust to coplanar triangles (2D overlap test) and degenerate ones (a zero-area triangle is
/// treated as its longest edge). Orientation predicates in double precision with a rounding
/// error bound: a sign is used only when it is certain; undecidable ones (coplanar float points
/// in a tilted plane, e.g. the planar quad columns of a cylinder, or a line grazing an edge) go
/// to the 2D test in the plane or to a distance test (touching within 1e-12 of the triangle
/// sizes counts). Only inputs within that tolerance of touching can be misjudged.
bool triangles_intersect(const Vec3& a0, const Vec3& a1, const Vec3& a2, const Vec3& b0,
                         const Vec3& b1, const Vec3& b2);

/// Exact Euclidean distance between two closed triangles, with the closest points (optional).
float triangle_distance(const Vec3& a0, const Vec3& a1, const Vec3& a2, const Vec3& b0,
                        const Vec3& b1, const Vec3& b2, Vec3* on_a = nullptr, Vec3* on_b = nullptr);

} // namespace tactile
