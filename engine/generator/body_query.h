// Geometric queries on a posed character, used to author contacts and to check them: body-part
// groups, closest points with a sign (how deep a point is inside the body), rays onto the body,
// nearest vertices.
//
// Groups follow the contact convention of the method (DESIGN.md): a vertex belongs to joint j's
// group when its skinning weight to j is >= 0.5 (at most one joint can reach that); vertices
// without such a joint belong to no group. A triangle's part is the most frequent dominant joint
// (largest weight) of its three vertices. Queries restricted to a set of joints look only at the
// triangles of those parts. A uniform grid over the posed triangles makes local queries cheap;
// everything is deterministic (sorted cell lists).
#pragma once

#include "engine/core/model.h"

#include <vector>

namespace tactile::gen {

class BodyQuery {
public:
  explicit BodyQuery(const Character& c);

  /// Poses the mesh by LBS with the given world matrices (FK of a pose) and rebuilds the grid.
  /// With a focus box, only triangles overlapping it enter the grid (local queries there).
  void set_pose(const std::vector<Mat4>& world);
  void set_pose(const std::vector<Mat4>& world, const Vec3& focus_lo, const Vec3& focus_hi);
  /// Poses the mesh; the grid holds only triangles near the vertices whose group is in
  /// `groups` (within `margin` of their bounding box): enough for max_depth of those groups.
  void set_pose_near(const std::vector<Mat4>& world, const std::vector<char>& groups, float margin);
  /// Uses the bind pose.
  void set_bind_pose();

  const std::vector<Vec3>& positions() const { return pos_; }
  const std::vector<Vec3>& normals() const { return nrm_; }
  /// Joint owning vertex v with weight >= 0.5, or -1.
  int group(int v) const { return group_[v]; }
  /// Joint with the largest weight on vertex v.
  int dominant(int v) const { return dominant_[v]; }
  /// Part (joint) of triangle t.
  int triangle_part(int t) const { return tri_part_[t]; }
  /// Weight of vertex v to joint j.
  float weight(int v, int j) const;
  /// A mask over skeleton joints (size skeleton.size()).
  std::vector<char> mask(const std::vector<int>& joints) const;

  struct Hit {
    bool found = false;
    int triangle = -1;
    Vec3 point = Vec3::Zero();
    Vec3 normal = Vec3::UnitY(); ///< interpolated vertex normal at the point
    float distance = 0;          ///< signed: negative when the query point is inside
  };
  /// Closest point on the triangles whose part is in `allowed`, within `radius`.
  Hit closest(const Vec3& p, const std::vector<char>& allowed, float radius) const;
  /// First hit of the ray origin + t dir (t > 0) on the allowed triangles (exhaustive).
  Hit raycast(const Vec3& origin, const Vec3& dir, const std::vector<char>& allowed) const;
  /// Vertex of group `group_joint` (weight >= 0.5) nearest to p, or -1.
  int nearest_in_group(const Vec3& p, int group_joint) const;

  /// Deepest penetration (>= 0) of the vertices with group in `probe` into the triangles with
  /// part in `into`, looking `radius` around each vertex; *worst receives the vertex (or -1).
  float max_depth(const std::vector<char>& probe, const std::vector<char>& into, float radius,
                  int* worst = nullptr) const;

private:
  void build_grid(const Vec3* focus_lo = nullptr, const Vec3* focus_hi = nullptr);
  void skin(const std::vector<Mat4>& world);
  const Character* c_;
  std::vector<int> group_, dominant_, tri_part_;
  std::vector<Vec3> pos_, nrm_;
  // Grid: sorted (cell key, triangle) pairs.
  float cell_ = 0.03f;
  Vec3 origin_ = Vec3::Zero();
  std::vector<std::pair<uint64_t, int>> cells_;
  uint64_t key(int x, int y, int z) const;
};

/// Closest point to p on triangle (a, b, c), with its barycentric coordinates.
Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, Vec3& bary);

} // namespace tactile::gen
