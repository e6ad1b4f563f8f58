// The character model every other module reads: Skeleton, Mesh, Skin, Character, Motion.
//
// Conventions: metres, +Y up, right-handed. Joints are stored in topological order
// (parents[i] < i, roots have parent -1). Rotations are unit quaternions. The reference pose
// of a Character is its bind pose: Skeleton::rest holds the local TRS of that pose, Mesh holds
// the vertex positions in that pose, and Skin::inverse_bind inverts the joints' world matrices
// in that pose, so linear blend skinning with the rest pose reproduces the mesh exactly.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace tactile {

using Vec3 = Eigen::Vector3f;
using Vec4 = Eigen::Vector4f;
using Quat = Eigen::Quaternionf;
using Mat3 = Eigen::Matrix3f;
using Mat4 = Eigen::Matrix4f;

/// A local joint transform: matrix = T * R * S (glTF order).
struct Transform {
  Vec3 translation = Vec3::Zero();
  Quat rotation = Quat::Identity();
  Vec3 scale = Vec3::Ones();

  Mat4 matrix() const;
  /// Decomposes an affine matrix (no shear expected; shear is dropped) into T, R, S.
  /// Negative determinants put the sign on the X scale.
  static Transform from_matrix(const Mat4& m);
};

/// The joint hierarchy with its reference (bind) pose.
struct Skeleton {
  std::vector<std::string> names;
  std::vector<int> parents;    ///< parents[i] < i, -1 for a root
  std::vector<Transform> rest; ///< local TRS of the reference pose

  int size() const { return static_cast<int>(names.size()); }
  /// Index of the joint with this exact name, or -1.
  int find(std::string_view name) const;
  /// Children of joint j, in index order.
  std::vector<int> children(int j) const;
  /// World matrices of the reference pose.
  std::vector<Mat4> rest_world() const;
  /// Throws tactile::Error when parents are not topological or sizes disagree.
  void validate() const;
};

/// One triangle mesh, all primitives of a file merged. part[v] says which source mesh a vertex
/// came from (an index into part_names), so per-mesh materials and rigid parts stay known.
struct Mesh {
  std::vector<Vec3> positions;
  std::vector<Vec3> normals; ///< unit, per vertex (area-weighted face normals when computed)
  std::vector<std::array<uint32_t, 3>> triangles;
  std::vector<int> part;
  std::vector<std::string> part_names;

  int vertex_count() const { return static_cast<int>(positions.size()); }
  int triangle_count() const { return static_cast<int>(triangles.size()); }
  /// Recomputes normals from positions (area-weighted).
  void compute_normals();
  /// Axis-aligned bounds of the positions; min > max for an empty mesh.
  void bounds(Vec3& min, Vec3& max) const;
};

/// Linear blend skinning data: up to kMaxInfluences (joint, weight) pairs per vertex, weights
/// normalised to sum 1 and sorted by decreasing weight; unused slots have weight 0, joint 0.
struct Skin {
  static constexpr int kMaxInfluences = 8;
  std::vector<std::array<int, kMaxInfluences>> joints;
  std::vector<std::array<float, kMaxInfluences>> weights;
  std::vector<Mat4> inverse_bind; ///< one per skeleton joint (identity for joints no vertex uses)

  /// Normalises weights, drops influences below 1e-6, sorts them. Throws on NaN or all-zero.
  void normalize();
};

/// Animation on a Skeleton: local TRS per frame and joint, row-major [frame * joints + joint].
/// translations always holds every joint's local translation (rest translation where the
/// source had no track), so the root translation is translations[frame * joints + 0] and the
/// humanoid hips translation is read the same way. scales is empty when the clip never scales.
struct Motion {
  std::string name;
  float fps = 30.0f;
  int frames = 0;
  int joints = 0;
  std::vector<Quat> rotations;
  std::vector<Vec3> translations;
  std::vector<Vec3> scales; ///< empty, or frames * joints

  float duration() const { return frames > 1 ? (frames - 1) / fps : 0.0f; }
  const Quat& rotation(int f, int j) const { return rotations[size_t(f) * joints + j]; }
  Quat& rotation(int f, int j) { return rotations[size_t(f) * joints + j]; }
  const Vec3& translation(int f, int j) const { return translations[size_t(f) * joints + j]; }
  Vec3& translation(int f, int j) { return translations[size_t(f) * joints + j]; }
  Vec3 scale(int f, int j) const {
    return scales.empty() ? Vec3::Ones() : scales[size_t(f) * joints + j];
  }
  /// A motion of `frames` frames holding the skeleton's rest pose.
  static Motion rest_pose(const Skeleton& s, int frames, float fps);
  /// Local transform of joint j at frame f.
  Transform local(int f, int j) const;
  /// Throws tactile::Error on size mismatch, non-finite values or non-unit quaternions.
  void validate(const Skeleton& s) const;
};

/// Resamples to a new frame rate: slerp for rotations, lerp for translations and scales.
/// The duration is kept; the last frame lands on the last source frame.
Motion resample(const Motion& m, float fps);

/// A skinned character in its reference pose. A BVH file gives a Character with an empty mesh.
struct Character {
  std::string name;
  std::string source_path;
  Skeleton skeleton;
  Mesh mesh;
  Skin skin;
  /// A humanoid map override for this character (a JSON file, map_humanoid in
  /// engine/humanoid/humanoid.h), given by the user (--map, --target-map); empty: automatic.
  std::string map_override;

  bool has_mesh() const { return !mesh.positions.empty(); }
  /// Throws tactile::Error naming source_path when the mesh cannot carry contacts or be
  /// measured: no triangles, no vertical extent, or every triangle of zero area. A character
  /// without a mesh passes (callers decide whether they need one).
  void require_usable_mesh() const;
  /// Height in metres: the mesh's vertical extent, or (no mesh) the skeleton's vertical extent
  /// in the rest pose times 1.1 (a head-top allowance).
  float height() const;
};

/// What a file holds: a character and its clips (a BVH holds one clip).
struct Asset {
  Character character;
  std::vector<Motion> clips;
  std::vector<std::string> warnings;
};

/// `c` scaled by k about the origin: vertex positions, every joint's rest translation, and the
/// inverse bind matrices (their translation), so that its bind pose and any motion whose hips
/// move k times as far skin to k times the original. Names, weights, parts are kept.
Character scaled_character(const Character& c, float k);

} // namespace tactile
