// Internals of the glTF reader shared by its files (not a public interface): checked accessor
// reads, the container pre-check (GLB chunks, JSON, uris), the node graph, and the animation
// sampler. Everything here throws tactile::Error naming the file and the glTF object at fault.
#pragma once

#include "engine/core/model.h"

#include <Eigen/Core>
#include <string>
#include <vector>

namespace tinygltf {
class Model;
}

namespace tactile::gltf {

using Mat4d = Eigen::Matrix4d;

/// What every reader step needs: the file (for messages), the parsed model, the warnings list.
struct Context {
  std::string file;
  const tinygltf::Model* model = nullptr;
  std::vector<std::string>* warnings = nullptr;

  [[noreturn]] void fail(const std::string& problem) const;
  void warn(const std::string& message) const;
};

/// Reads accessor `index` as doubles, `count * components` values (sparse accessors applied,
/// normalized integers mapped to [0,1] / [-1,1] as the glTF spec says). `what` names the use
/// in messages ("POSITION of mesh 'Body'"). Fails when the index, type, bounds or values
/// (NaN/Inf) are invalid; `components` is the expected component count (1, 3, 4, 16).
std::vector<double> read_accessor(const Context& ctx, int index, int components,
                                  const std::string& what);
/// Reads an integer accessor (indices, JOINTS_n) without normalization. Fails on float types.
std::vector<uint32_t> read_accessor_uint(const Context& ctx, int index, int components,
                                         const std::string& what);
/// The element count of accessor `index` (fails when the index is invalid).
size_t accessor_count(const Context& ctx, int index, const std::string& what);

/// Checks the raw file before tinygltf sees it: GLB header and chunk sizes (truncation), JSON
/// syntax, and every buffer/image uri (a uri that leaves the file's folder, is absolute or has
/// a scheme other than data: is refused; a missing external buffer is reported by name).
void precheck_container(const std::string& file, const std::vector<unsigned char>& bytes,
                        bool binary);

/// Percent-decodes a uri; true when it is a relative path that stays inside its folder.
bool uri_stays_inside(const std::string& uri, std::string* decoded);

/// The node graph: parent of every node (-1 for roots), local and world matrices of the node
/// pose (double precision), and each node's own TRS. Fails on cycles or shared children.
struct NodeGraph {
  std::vector<int> parent;
  std::vector<Mat4d> local;
  std::vector<Mat4d> world;
  std::vector<Transform> trs;
  std::vector<std::string> names; ///< node name, or "node N" when unnamed
};
NodeGraph build_node_graph(const Context& ctx);

/// The skeleton of a file: the joints of every skin plus their ancestor nodes, in a stable
/// topological order (node index order when that is already topological), with the reference
/// (bind) pose taken from the inverse bind matrices where the node pose differs from them.
struct SkeletonBuild {
  Skeleton skeleton;
  std::vector<int> joint_nodes;             ///< skeleton joint -> node
  std::vector<int> node_joint;              ///< node -> skeleton joint, or -1
  std::vector<Mat4d> rest_world;            ///< world matrices of skeleton.rest (double FK)
  std::vector<std::vector<Mat4d>> skin_ibm; ///< per skin, per skin joint (identity if absent)
};
/// Fails when the file has no skin (a character needs one) or a skin is malformed.
SkeletonBuild build_skeleton(const Context& ctx, const NodeGraph& graph);

/// Merges every mesh of the file into one Mesh in the reference pose (world space) and its
/// Skin: skinned meshes through their skin, rigid meshes under a skeleton node bound to that
/// node with weight 1; other meshes are skipped with a warning. Skin::inverse_bind is left to
/// the caller. Points and lines are skipped with a warning; strips and fans are converted.
void build_mesh(const Context& ctx, const NodeGraph& graph, const SkeletonBuild& sk, Mesh& mesh,
                Skin& skin);

/// Samples every animation of the file onto the skeleton whose joint j is node
/// `joint_nodes[j]`; unanimated properties keep the node's own TRS. One Motion per clip.
std::vector<Motion> read_animations(const Context& ctx, const NodeGraph& graph,
                                    const std::vector<int>& joint_nodes);

/// Frame rate for a set of key times (seconds): the rate the keys were baked at when 1/median
/// spacing is within 3% of a common rate (10, 12, 15, 20, 24, 25, 30, 48, 50, 60, 90, 100, 120)
/// on whose frame grid every key lies (within 2% of a frame); for sparser keys the first of 24,
/// 25, 30, 50, 60, 120 whose grid holds them, else the one of those within 3% of the spacing,
/// else 120 when keys are denser than 120/s, else 30. A single pose (all keys at one time) gets
/// 30. With `curves` (a CUBICSPLINE channel: keys are curve points, the motion lies between
/// them) no rate below 24 is taken from the spacing: keys on twos at 24 fps stay 24 fps.
float detect_fps(const std::vector<double>& key_times, bool curves = false);

} // namespace tactile::gltf
