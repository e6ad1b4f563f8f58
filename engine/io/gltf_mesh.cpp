// Mesh and skin assembly of the glTF reader: every primitive of every mesh node is brought into
// the reference pose in world space and appended to one Mesh, with its influences mapped from
// skin joint indices to skeleton joints.
//
// A skinned vertex v of skin s lands at sum_k w_k * R_k * IBM_k * v, R_k the reference world
// matrix of joint k (exactly the vertex glTF would draw with the skeleton in the reference
// pose). A rigid mesh under skeleton node J lands at R_J * C * v, C the chain of local node
// matrices from J down to the mesh node, and is bound to J with weight 1.
#include "engine/core/error.h"
#include "engine/io/gltf_internal.h"

#include <tiny_gltf.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

namespace tactile::gltf {

namespace {

using Mat3d = Eigen::Matrix3d;
using Vec3d = Eigen::Vector3d;

/// Triangle list of one primitive, strips and fans converted; degenerate strip/fan triangles
/// dropped. Returns false (with a warning) for points and lines.
bool primitive_triangles(const Context& ctx, const tinygltf::Primitive& prim, size_t vcount,
                         const std::string& what, std::vector<std::array<uint32_t, 3>>& tris) {
  const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
  if (mode == TINYGLTF_MODE_POINTS || mode == TINYGLTF_MODE_LINE ||
      mode == TINYGLTF_MODE_LINE_LOOP || mode == TINYGLTF_MODE_LINE_STRIP) {
    ctx.warn(what + " draws points or lines; skipped (only triangles are read)");
    return false;
  }
  if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
      mode != TINYGLTF_MODE_TRIANGLE_FAN)
    ctx.fail(what + " has an unknown primitive mode " + std::to_string(mode));
  std::vector<uint32_t> idx;
  if (prim.indices >= 0) {
    idx = read_accessor_uint(ctx, prim.indices, 1, "indices of " + what);
  } else {
    idx.resize(vcount);
    for (size_t i = 0; i < vcount; ++i)
      idx[i] = uint32_t(i);
  }
  for (uint32_t i : idx)
    if (i >= vcount)
      ctx.fail("indices of " + what + " refer to vertex " + std::to_string(i) + " of " +
               std::to_string(vcount));
  tris.clear();
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    if (idx.size() % 3 != 0)
      ctx.warn(what + ": index count " + std::to_string(idx.size()) +
               " is not a multiple of 3; the last indices are ignored");
    for (size_t t = 0; t + 2 < idx.size(); t += 3)
      tris.push_back({idx[t], idx[t + 1], idx[t + 2]});
    return true;
  }
  for (size_t t = 2; t < idx.size(); ++t) {
    std::array<uint32_t, 3> tri;
    if (mode == TINYGLTF_MODE_TRIANGLE_STRIP)
      tri = t % 2 == 0 ? std::array<uint32_t, 3>{idx[t - 2], idx[t - 1], idx[t]}
                       : std::array<uint32_t, 3>{idx[t - 1], idx[t - 2], idx[t]};
    else
      tri = {idx[0], idx[t - 1], idx[t]};
    if (tri[0] != tri[1] && tri[1] != tri[2] && tri[0] != tri[2]) tris.push_back(tri);
  }
  return true;
}

int attribute(const tinygltf::Primitive& p, const std::string& name) {
  auto it = p.attributes.find(name);
  return it == p.attributes.end() ? -1 : it->second;
}

/// Area-weighted normals for vertices [v0, v1) from the given triangles (local indices).
void compute_range_normals(Mesh& mesh, size_t v0, size_t v1,
                           const std::vector<std::array<uint32_t, 3>>& tris) {
  for (size_t v = v0; v < v1; ++v)
    mesh.normals[v] = Vec3::Zero();
  for (const auto& t : tris) {
    const Vec3& a = mesh.positions[v0 + t[0]];
    const Vec3& b = mesh.positions[v0 + t[1]];
    const Vec3& c = mesh.positions[v0 + t[2]];
    Vec3 nrm = (b - a).cross(c - a);
    for (int k = 0; k < 3; ++k)
      mesh.normals[v0 + t[k]] += nrm;
  }
  for (size_t v = v0; v < v1; ++v) {
    float l = mesh.normals[v].norm();
    mesh.normals[v] = l > 0 ? Vec3(mesh.normals[v] / l) : Vec3(0, 1, 0);
  }
}

/// Nearest skeleton node at or above `node`, with the local chain from it down to `node`.
int attach_point(const NodeGraph& g, const SkeletonBuild& sk, int node, Mat4d& chain) {
  chain = Mat4d::Identity();
  for (int k = node; k >= 0; k = g.parent[k]) {
    if (sk.node_joint[k] >= 0) return sk.node_joint[k];
    chain = g.local[k] * chain;
  }
  return -1;
}

} // namespace

void build_mesh(const Context& ctx, const NodeGraph& graph, const SkeletonBuild& sk, Mesh& mesh,
                Skin& skin) {
  const auto& m = *ctx.model;
  std::map<std::string, int> name_uses;
  size_t unweighted = 0, weighed = 0;
  // Vertices whose weights do not sum to 1 (the glTF spec asks for 1; normalised here).
  size_t off_sum = 0;
  double low_sum = std::numeric_limits<double>::max(), high_sum = 0;
  for (size_t ni = 0; ni < m.nodes.size(); ++ni) {
    const auto& node = m.nodes[ni];
    if (node.mesh < 0) continue;
    if (size_t(node.mesh) >= m.meshes.size())
      ctx.fail("node " + std::to_string(ni) + " refers to mesh " + std::to_string(node.mesh) +
               ", which does not exist");
    const auto& gm = m.meshes[node.mesh];
    // Part name: the node's name (the object name artists see), else the mesh's.
    std::string mname = !node.name.empty() ? node.name
                        : !gm.name.empty() ? gm.name
                                           : "mesh " + std::to_string(node.mesh);
    const std::string what_mesh =
        "mesh " + std::to_string(node.mesh) + " (node '" + graph.names[ni] + "')";
    const bool skinned = node.skin >= 0;
    if (skinned && size_t(node.skin) >= m.skins.size())
      ctx.fail(what_mesh + " uses skin " + std::to_string(node.skin) + ", which does not exist");
    Mat4d chain;
    const int attach = attach_point(graph, sk, int(ni), chain);
    if (!skinned && attach < 0) {
      ctx.warn(what_mesh + " is neither skinned nor under a skeleton node; skipped");
      continue;
    }
    if (!gm.weights.empty() || std::any_of(gm.primitives.begin(), gm.primitives.end(),
                                           [](const auto& p) { return !p.targets.empty(); }))
      ctx.warn(what_mesh + " has morph targets; the base shape is used");
    if (name_uses[mname]++ > 0) mname += " (" + graph.names[ni] + ")";
    std::map<std::string, int> node_parts; // part name -> index, for this node

    for (size_t pi = 0; pi < gm.primitives.size(); ++pi) {
      const auto& prim = gm.primitives[pi];
      const std::string what = what_mesh + " primitive " + std::to_string(pi);
      const int pos_acc = attribute(prim, "POSITION");
      if (pos_acc < 0) {
        ctx.warn(what + " has no POSITION; skipped");
        continue;
      }
      const size_t nv = accessor_count(ctx, pos_acc, what);
      std::vector<std::array<uint32_t, 3>> tris;
      if (!primitive_triangles(ctx, prim, nv, what, tris)) continue;
      // Core glTF stores positions and normals as floats; other types need KHR_mesh_quantization
      // (not read here). A mesh of bytes read as positions is a lattice of coincident triangles.
      auto require_float = [&](int acc, const char* name) {
        if (ctx.model->accessors[size_t(acc)].componentType != TINYGLTF_COMPONENT_TYPE_FLOAT)
          ctx.fail(std::string(name) + " of " + what +
                   " is not stored as floats (glTF needs FLOAT there; quantized meshes, "
                   "KHR_mesh_quantization, are not supported)");
      };
      require_float(pos_acc, "POSITION");
      const auto pos = read_accessor(ctx, pos_acc, 3, "POSITION of " + what);
      std::vector<double> nrm;
      if (int a = attribute(prim, "NORMAL"); a >= 0) {
        if (accessor_count(ctx, a, what) != nv)
          ctx.fail("NORMAL of " + what + " has the wrong count");
        require_float(a, "NORMAL");
        nrm = read_accessor(ctx, a, 3, "NORMAL of " + what);
      }
      // Influences of every JOINTS_n/WEIGHTS_n set, merged per vertex.
      std::vector<std::vector<std::pair<int, double>>> infl;
      const bool use_skin =
          skinned && attribute(prim, "JOINTS_0") >= 0 && attribute(prim, "WEIGHTS_0") >= 0;
      if (skinned && !use_skin) {
        if (attach < 0) {
          ctx.warn(what + " is on a skinned node but has no JOINTS_0/WEIGHTS_0; skipped");
          continue;
        }
        ctx.warn(what + " is on a skinned node but has no JOINTS_0/WEIGHTS_0; bound rigidly");
      }
      if (use_skin) {
        const auto& gskin = m.skins[node.skin];
        infl.resize(nv);
        for (int set = 0;; ++set) {
          int ja = attribute(prim, "JOINTS_" + std::to_string(set));
          int wa = attribute(prim, "WEIGHTS_" + std::to_string(set));
          if (ja < 0 || wa < 0) break;
          if (accessor_count(ctx, ja, what) != nv || accessor_count(ctx, wa, what) != nv)
            ctx.fail("JOINTS_/WEIGHTS_" + std::to_string(set) + " of " + what +
                     " have the wrong count");
          auto jv = read_accessor_uint(ctx, ja, 4, "JOINTS_" + std::to_string(set) + " of " + what);
          auto wv = read_accessor(ctx, wa, 4, "WEIGHTS_" + std::to_string(set) + " of " + what);
          for (size_t v = 0; v < nv; ++v)
            for (int k = 0; k < 4; ++k) {
              double w = wv[v * 4 + k];
              if (w < 0)
                ctx.fail("WEIGHTS_" + std::to_string(set) + " of " + what +
                         " has a negative weight at vertex " + std::to_string(v));
              if (w == 0) continue;
              uint32_t sj = jv[v * 4 + k];
              if (sj >= gskin.joints.size())
                ctx.fail("JOINTS_" + std::to_string(set) + " of " + what + " refers to joint " +
                         std::to_string(sj) + " of a skin with " +
                         std::to_string(gskin.joints.size()));
              auto& list = infl[v];
              auto it = std::find_if(list.begin(), list.end(),
                                     [&](const auto& e) { return e.first == int(sj); });
              if (it != list.end())
                it->second += w;
              else
                list.push_back({int(sj), w});
            }
        }
      }

      // Part: one per mesh node, unless primitives name their own (save_glb's extras).
      std::string pname = mname;
      if (prim.extras.IsObject() && prim.extras.Has("tactile_part") &&
          prim.extras.Get("tactile_part").IsString())
        pname = prim.extras.Get("tactile_part").Get<std::string>();
      auto [slot, fresh] = node_parts.try_emplace(pname, int(mesh.part_names.size()));
      if (fresh) mesh.part_names.push_back(pname);
      const int part = slot->second;

      // Reference-pose positions and normals.
      const size_t v0 = mesh.positions.size();
      mesh.positions.resize(v0 + nv);
      mesh.normals.resize(v0 + nv);
      mesh.part.resize(v0 + nv, part);
      skin.joints.resize(v0 + nv);
      skin.weights.resize(v0 + nv);
      bool bad_normal = nrm.empty();
      Mat4d rigid = Mat4d::Identity();
      Mat3d rigid_n = Mat3d::Identity();
      if (!use_skin) {
        rigid = sk.rest_world[attach] * chain;
        rigid_n = rigid.block<3, 3>(0, 0).inverse().transpose();
      }
      std::vector<Mat4d> skin_mats;
      if (use_skin) {
        const auto& gskin = m.skins[node.skin];
        skin_mats.resize(gskin.joints.size());
        for (size_t k = 0; k < gskin.joints.size(); ++k)
          skin_mats[k] = sk.rest_world[sk.node_joint[gskin.joints[k]]] * sk.skin_ibm[node.skin][k];
      }
      for (size_t v = 0; v < nv; ++v) {
        std::array<int, Skin::kMaxInfluences> js{};
        std::array<float, Skin::kMaxInfluences> ws{};
        Mat4d a = rigid;
        Mat3d an = rigid_n;
        if (use_skin) {
          auto& list = infl[v];
          const auto& gskin = m.skins[node.skin];
          ++weighed;
          if (list.empty()) {
            ++unweighted;
            list.push_back({0, 1.0});
          }
          double total = 0;
          for (const auto& e : list)
            total += e.second;
          if (std::abs(total - 1.0) > 0.01) {
            ++off_sum;
            low_sum = std::min(low_sum, total);
            high_sum = std::max(high_sum, total);
          }
          std::sort(list.begin(), list.end(),
                    [](const auto& x, const auto& y) { return x.second > y.second; });
          if (list.size() > size_t(Skin::kMaxInfluences)) list.resize(Skin::kMaxInfluences);
          double sum = 0;
          for (const auto& e : list)
            sum += e.second;
          a = Mat4d::Zero();
          for (size_t k = 0; k < list.size(); ++k) {
            double w = list[k].second / sum;
            a += w * skin_mats[list[k].first];
            js[k] = sk.node_joint[gskin.joints[list[k].first]];
            ws[k] = float(w);
          }
          an = a.block<3, 3>(0, 0).inverse().transpose();
        } else {
          js[0] = attach;
          ws[0] = 1.0f;
        }
        Vec3d p(pos[v * 3], pos[v * 3 + 1], pos[v * 3 + 2]);
        mesh.positions[v0 + v] = (a.block<3, 3>(0, 0) * p + a.block<3, 1>(0, 3)).cast<float>();
        if (!mesh.positions[v0 + v].allFinite())
          ctx.fail("POSITION of " + what + " is not finite in the reference pose at vertex " +
                   std::to_string(v));
        if (!nrm.empty()) {
          Vec3d n = an * Vec3d(nrm[v * 3], nrm[v * 3 + 1], nrm[v * 3 + 2]);
          double l = n.norm();
          if (l > 1e-12 && std::isfinite(l))
            mesh.normals[v0 + v] = (n / l).cast<float>();
          else
            bad_normal = true;
        }
        skin.joints[v0 + v] = js;
        skin.weights[v0 + v] = ws;
      }
      if (bad_normal) compute_range_normals(mesh, v0, v0 + nv, tris);
      for (const auto& t : tris)
        mesh.triangles.push_back({uint32_t(v0 + t[0]), uint32_t(v0 + t[1]), uint32_t(v0 + t[2])});
    }
  }
  if (weighed > 0 && unweighted == weighed)
    ctx.fail("every one of the " + std::to_string(weighed) +
             " skinned vertices has zero weights (WEIGHTS_0 all 0): the mesh cannot follow the "
             "skeleton");
  if (unweighted > 0)
    ctx.warn(std::to_string(unweighted) +
             " skinned vertices have no non-zero weight; bound to their skin's first joint");
  if (off_sum > 0) {
    char range[64];
    std::snprintf(range, sizeof range, "%.3g to %.3g", low_sum, high_sum);
    ctx.warn(std::to_string(off_sum) + " of " + std::to_string(weighed) +
             " skinned vertices have weights that do not sum to 1 (" + range +
             "); normalised to 1");
  }
  try {
    skin.normalize();
  } catch (const Error& e) {
    ctx.fail(e.what());
  }
}

} // namespace tactile::gltf
