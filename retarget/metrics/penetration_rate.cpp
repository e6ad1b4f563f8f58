#include "retarget/metrics/penetration_rate.h"

#include "engine/core/error.h"
#include "retarget/contacts/kdtree.h"

namespace tactile {
namespace {

bool is_limb(int g) {
  switch (Canon(g)) {
  case Canon::LeftArm:
  case Canon::LeftForeArm:
  case Canon::LeftHand:
  case Canon::RightArm:
  case Canon::RightForeArm:
  case Canon::RightHand:
  case Canon::LeftUpLeg:
  case Canon::LeftLeg:
  case Canon::LeftFoot:
  case Canon::LeftToeBase:
  case Canon::RightUpLeg:
  case Canon::RightLeg:
  case Canon::RightFoot:
  case Canon::RightToeBase:
    return true;
  default:
    return false;
  }
}

KdTree<3> tree_of(std::span<const Vec3> positions, const std::vector<uint32_t>& ids) {
  std::vector<std::array<float, 3>> pts(ids.size());
  for (size_t i = 0; i < ids.size(); ++i) {
    const Vec3& p = positions[ids[i]];
    pts[i] = {p.x(), p.y(), p.z()};
  }
  return KdTree<3>(pts);
}

} // namespace

PenetrationRate::PenetrationRate(const Character& c, const CanonRig& rig, float margin,
                                 bool ignore_rest) {
  if (!c.has_mesh()) throw Error(c.source_path, "penetration rate needs a mesh");
  vertex_count_ = c.mesh.vertex_count();
  VertexGroups g = build_vertex_groups(rig, c.mesh.triangles);
  std::vector<uint32_t> limbs;
  for (int v = 0; v < vertex_count_; ++v) {
    int k = g.vertex_group[v];
    if (k < 0) continue;
    (is_limb(k) ? limbs : body_).push_back(uint32_t(v));
  }
  if (limbs.empty()) throw Error(c.source_path, "penetration rate: no limb vertices");
  if (body_.empty()) throw Error(c.source_path, "penetration rate: no body vertices");
  const float h = rig.height > 0 ? rig.height : c.height();
  const float band2 = (margin * h) * (margin * h);
  KdTree<3> tree = tree_of(c.mesh.positions, body_);
  // The bind normals that pose_mesh skins (computed when the file has none).
  Mesh computed;
  const Mesh* reference = &c.mesh;
  if (ignore_rest && c.mesh.normals.size() != c.mesh.positions.size()) {
    computed = c.mesh;
    computed.compute_normals();
    reference = &computed;
  }
  for (uint32_t v : limbs) {
    const Vec3& p = c.mesh.positions[v];
    float d2 = 0;
    const int k = tree.nearest({p.x(), p.y(), p.z()}, &d2);
    if (d2 < band2) continue;
    const uint32_t b = body_[size_t(k)];
    if (ignore_rest && (p - reference->positions[b]).dot(reference->normals[b]) < 0) {
      ++rest_inside_;
      continue;
    }
    limb_.push_back(v);
  }
}

double PenetrationRate::rate(std::span<const Vec3> positions, std::span<const Vec3> normals) const {
  if (int(positions.size()) != vertex_count_ || int(normals.size()) != vertex_count_)
    throw Error("penetration rate: expected " + std::to_string(vertex_count_) +
                " posed positions and normals");
  if (limb_.empty()) return 0.0;
  KdTree<3> tree = tree_of(positions, body_);
  int inside = 0;
  for (uint32_t v : limb_) {
    const Vec3& p = positions[v];
    int k = tree.nearest({p.x(), p.y(), p.z()});
    uint32_t b = body_[k];
    if ((p - positions[b]).dot(normals[b]) < 0) ++inside;
  }
  return double(inside) / double(limb_.size());
}

} // namespace tactile
