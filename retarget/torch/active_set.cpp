#include "retarget/torch/active_set.h"

namespace tactile::energy {

void ActiveSet::add_terms(const TorchRig& rig, const CanonFk& fk, Terms& t) const {
  if (!has_contacts && !has_pen) return;
  Tensor verts = canon_skin(fk, rows);
  if (has_contacts) t.j2j = e_j2j(verts, contacts);
  if (has_pen) t.penetration = e_int(rig, verts, pen);
}

ActiveSetBuilder::ActiveSetBuilder(int vertex_count, std::vector<std::array<uint32_t, 3>> triangles)
    : triangles_(std::move(triangles)), vertex_slot_(vertex_count, -1),
      triangle_slot_(triangles_.size(), -1) {}

ActiveSet ActiveSetBuilder::build(const TorchRig& rig,
                                  const std::vector<std::pair<uint32_t, uint32_t>>& contacts,
                                  const std::vector<TrianglePair>& pairs,
                                  const std::vector<float>& weights, double sigma) {
  ActiveSet a;
  std::vector<int64_t> subset;
  auto slot = [&](uint32_t v) {
    if (vertex_slot_[v] < 0) {
      vertex_slot_[v] = int(subset.size());
      subset.push_back(v);
    }
    return uint32_t(vertex_slot_[v]);
  };
  std::vector<std::vector<std::pair<uint32_t, uint32_t>>> contact_slots(1);
  for (auto [i, j] : contacts)
    contact_slots[0].emplace_back(slot(i), slot(j));
  a.pen.sigma = sigma;
  a.pen.pairs.resize(1);
  a.pen.weights.resize(1);
  std::vector<uint32_t> used;
  auto tslot = [&](uint32_t f) {
    if (triangle_slot_[f] < 0) {
      triangle_slot_[f] = int(a.pen.triangles.size());
      used.push_back(f);
      const auto& t = triangles_[f];
      a.pen.triangles.push_back({slot(t[0]), slot(t[1]), slot(t[2])});
    }
    return uint32_t(triangle_slot_[f]);
  };
  for (size_t p = 0; p < pairs.size(); ++p) {
    if (weights[p] <= 0) continue;
    a.pen.pairs[0].push_back(tslot(pairs[p].first));
    a.pen.pairs[0].push_back(tslot(pairs[p].second));
    a.pen.weights[0].push_back(weights[p]);
  }
  for (int64_t v : subset)
    vertex_slot_[v] = -1;
  for (uint32_t f : used)
    triangle_slot_[f] = -1;
  a.has_contacts = !contact_slots[0].empty();
  a.has_pen = !a.pen.pairs[0].empty();
  if (!subset.empty()) {
    Tensor idx = torch::from_blob(subset.data(), {int64_t(subset.size())}, torch::kInt64).clone();
    a.rows = skin_rows(rig, idx);
  }
  a.contacts = ContactPairs::build(contact_slots, a.rows.size());
  return a;
}

} // namespace tactile::energy
