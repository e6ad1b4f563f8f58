#include "retarget/torch/energy_torch.h"

#include "engine/core/error.h"
#include "retarget/penetration/cone_field.h"

#include <cmath>

namespace tactile::energy {
namespace {

torch::TensorOptions f32() {
  return torch::TensorOptions().dtype(torch::kFloat32);
}
torch::TensorOptions i64() {
  return torch::TensorOptions().dtype(torch::kInt64);
}

Tensor index_tensor(const std::vector<int64_t>& v) {
  return torch::from_blob(const_cast<int64_t*>(v.data()), {int64_t(v.size())}, i64()).clone();
}

// The cone-field E_int as an autograd Function (see e_int in the header).
struct ConeFieldFunction : public torch::autograd::Function<ConeFieldFunction> {
  static Tensor forward(torch::autograd::AutogradContext* ctx, const Tensor& verts,
                        const PenetrationPairs* p, bool need_grad) {
    Tensor v = verts.contiguous();
    const int64_t N = v.size(0), S = v.size(1);
    Tensor out = torch::zeros({N}, f32());
    float* e = out.data_ptr<float>();
    Tensor grad = need_grad ? torch::zeros_like(v) : Tensor();
    const float* pos = v.data_ptr<float>();
    float* g = need_grad ? grad.data_ptr<float>() : nullptr;
    for (int64_t n = 0; n < N; ++n) {
      const auto& pairs = p->pairs[n];
      if (pairs.empty()) continue;
      ConeFieldInput in;
      in.positions = pos + n * S * 3;
      in.vertex_count = int(S);
      in.triangles = p->triangles.empty() ? nullptr : p->triangles.data()->data();
      in.triangle_count = int(p->triangles.size());
      in.pairs = pairs.data();
      in.weights = p->weights[n].data();
      in.pair_count = int(pairs.size() / 2);
      in.sigma = p->sigma;
      e[n] = float(cone_field_energy(in, g ? g + n * S * 3 : nullptr));
    }
    ctx->saved_data["grad"] = grad;
    return out;
  }
  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grad_out) {
    Tensor g = ctx->saved_data["grad"].toTensor();
    if (!g.defined()) return {Tensor(), Tensor(), Tensor()};
    return {g * grad_out[0].view({-1, 1, 1}), Tensor(), Tensor()};
  }
};

} // namespace

TorchRig TorchRig::build(const CanonRig& rig) {
  TorchRig t;
  t.present = torch::zeros({kCanonCount}, torch::TensorOptions().dtype(torch::kBool));
  t.offsets = torch::zeros({kCanonCount, 3}, f32());
  auto pa = t.present.accessor<bool, 1>();
  auto oa = t.offsets.accessor<float, 2>();
  for (int k = 0; k < kCanonCount; ++k) {
    pa[k] = rig.present[k];
    int p = kCanonParent[k];
    if (p >= 0)
      for (int j = 0; j < 3; ++j)
        oa[k][j] = rig.rest_pos[k][j] - rig.rest_pos[p][j];
  }
  t.height = rig.height;
  t.ground = rig.ground;
  t.foot_height = {rig.heel_height[0], rig.toe_height[0], rig.heel_height[1], rig.toe_height[1]};
  t.foot_level =
      torch::tensor({t.foot_height[0], t.foot_height[1], t.foot_height[2], t.foot_height[3]},
                    f32()) +
      rig.ground;
  t.present_weight = t.present.to(torch::kFloat32);
  for (int k = 0; k < kCanonCount; ++k)
    t.all_present = t.all_present && rig.present[k];

  // FK levels by depth.
  std::array<int, kCanonCount> depth{};
  int max_depth = 0;
  for (int k = 0; k < kCanonCount; ++k) {
    depth[k] = kCanonParent[k] < 0 ? 0 : depth[kCanonParent[k]] + 1;
    max_depth = std::max(max_depth, depth[k]);
  }
  std::vector<std::vector<int64_t>> levels(max_depth + 1);
  for (int k = 0; k < kCanonCount; ++k)
    levels[depth[k]].push_back(k);
  std::vector<int64_t> inverse(kCanonCount);
  int64_t at = 0;
  for (int l = 0; l <= max_depth; ++l) {
    std::vector<int64_t> parent_local;
    Tensor off = torch::zeros({int64_t(levels[l].size()), 3, 1}, f32());
    for (size_t i = 0; i < levels[l].size(); ++i) {
      int k = int(levels[l][i]);
      inverse[k] = at++;
      for (int j = 0; j < 3; ++j)
        off[i][j][0] = oa[k][j];
      if (l > 0) {
        const auto& prev = levels[l - 1];
        int64_t pi = std::find(prev.begin(), prev.end(), kCanonParent[k]) - prev.begin();
        parent_local.push_back(pi);
      }
    }
    t.level_joints.push_back(index_tensor(levels[l]));
    t.level_parent.push_back(index_tensor(parent_local));
    t.level_offsets.push_back(off);
  }
  t.level_order_inverse = index_tensor(inverse);

  // Dense canonical skinning rows.
  const int64_t V = int64_t(rig.skin_joint.size());
  if (rig.skin_weight.size() != size_t(V) || rig.skin_offset.size() != size_t(V))
    throw Error("canonical rig: skinning tables of different sizes");
  t.skin = torch::zeros({V, kSkinColumns}, f32());
  t.skin_const = torch::zeros({V, 3}, f32());
  float* s = t.skin.data_ptr<float>();
  float* b = t.skin_const.data_ptr<float>();
  for (int64_t v = 0; v < V; ++v) {
    float* row = s + v * kSkinColumns;
    for (int i = 0; i < Skin::kMaxInfluences; ++i) {
      int c = rig.skin_joint[v][i];
      if (c == -2) break;
      float w = rig.skin_weight[v][i];
      const Vec3& o = rig.skin_offset[v][i];
      if (c < 0) {
        for (int j = 0; j < 3; ++j)
          b[v * 3 + j] += w * o[j];
      } else if (c < kCanonCount) {
        for (int j = 0; j < 3; ++j)
          row[c * 3 + j] += w * o[j];
        row[3 * kCanonCount + c] += w;
      } else {
        throw Error("canonical rig: skinning joint out of range");
      }
    }
  }
  return t;
}

// ---- rotations ---------------------------------------------------------------------------

Tensor quat_to_matrix(const Tensor& q_in) {
  Tensor q = q_in / q_in.norm(2, -1, true);
  auto c = q.unbind(-1);
  const Tensor &x = c[0], &y = c[1], &z = c[2], &w = c[3];
  Tensor xx = x * x, yy = y * y, zz = z * z, xy = x * y, xz = x * z, yz = y * z;
  Tensor wx = w * x, wy = w * y, wz = w * z;
  Tensor r = torch::stack({1 - 2 * (yy + zz), 2 * (xy - wz), 2 * (xz + wy), //
                           2 * (xy + wz), 1 - 2 * (xx + zz), 2 * (yz - wx), //
                           2 * (xz - wy), 2 * (yz + wx), 1 - 2 * (xx + yy)},
                          -1);
  auto sizes = q.sizes().vec();
  sizes.back() = 3;
  sizes.push_back(3);
  return r.view(sizes);
}

Tensor axis_angle_to_matrix(const Tensor& a) {
  // [a]x as a linear map of a: K.flatten = a @ G.
  static const Tensor G = [] {
    Tensor g = torch::zeros({3, 9}, f32());
    g[2][1] = -1, g[1][2] = 1, g[2][3] = 1, g[0][5] = -1, g[1][6] = -1, g[0][7] = 1;
    return g;
  }();
  auto sizes = a.sizes().vec();
  sizes.back() = 3;
  sizes.push_back(3);
  return torch::matrix_exp(torch::matmul(a, G).view(sizes));
}

Tensor matrix_from_6d(const Tensor& d6) {
  Tensor a1 = d6.narrow(-1, 0, 3), a2 = d6.narrow(-1, 3, 3);
  Tensor b1 =
      torch::nn::functional::normalize(a1, torch::nn::functional::NormalizeFuncOptions().dim(-1));
  Tensor b2 = a2 - (b1 * a2).sum(-1, true) * b1;
  b2 = torch::nn::functional::normalize(b2, torch::nn::functional::NormalizeFuncOptions().dim(-1));
  Tensor b3 = torch::cross(b1, b2, -1);
  return torch::stack({b1, b2, b3}, -1);
}

Tensor pose_rotations(const std::vector<CanonPose>& poses) {
  Tensor q = torch::empty({int64_t(poses.size()), kCanonCount, 4}, f32());
  float* d = q.data_ptr<float>();
  for (size_t n = 0; n < poses.size(); ++n)
    for (int k = 0; k < kCanonCount; ++k)
      for (int j = 0; j < 4; ++j)
        *d++ = poses[n].local[k].coeffs()[j];
  return quat_to_matrix(q);
}

Tensor pose_hips(const std::vector<CanonPose>& poses) {
  Tensor h = torch::empty({int64_t(poses.size()), 3}, f32());
  float* d = h.data_ptr<float>();
  for (const CanonPose& p : poses)
    for (int j = 0; j < 3; ++j)
      *d++ = p.hips[j];
  return h;
}

CanonPose pose_from_tensors(const Tensor& local, const Tensor& hips) {
  Tensor l = local.detach().to(torch::kFloat32).contiguous();
  Tensor h = hips.detach().to(torch::kFloat32).contiguous();
  const float* r = l.data_ptr<float>();
  CanonPose pose;
  for (int k = 0; k < kCanonCount; ++k) {
    Mat3 m;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        m(i, j) = r[k * 9 + i * 3 + j];
    pose.local[k] = Quat(m).normalized();
  }
  for (int j = 0; j < 3; ++j)
    pose.hips[j] = h.data_ptr<float>()[j];
  return pose;
}

// ---- FK and skinning --------------------------------------------------------------------

namespace {

// 3x3 row-major helpers for the fused FK.
inline void mul33(const float* a, const float* b, float* c) { // c = a b
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      c[i * 3 + j] = a[i * 3] * b[j] + a[i * 3 + 1] * b[3 + j] + a[i * 3 + 2] * b[6 + j];
}
inline void add_mul33_bt(const float* a, const float* b, float* c) { // c += a b^T
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      c[i * 3 + j] +=
          a[i * 3] * b[j * 3] + a[i * 3 + 1] * b[j * 3 + 1] + a[i * 3 + 2] * b[j * 3 + 2];
}
inline void mul33_at(const float* a, const float* b, float* c) { // c = a^T b
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      c[i * 3 + j] = a[i] * b[j] + a[3 + i] * b[3 + j] + a[6 + i] * b[6 + j];
}

} // namespace

void fk_frame_forward(const float* offsets, const bool* present, const float* l, const float* hips,
                      float* d, float* p) {
  std::copy(l, l + 9, d);
  std::copy(hips, hips + 3, p);
  for (int k = 1; k < kCanonCount; ++k) {
    const int q = kCanonParent[k];
    const float* dq = d + q * 9;
    if (present[k])
      mul33(dq, l + k * 9, d + k * 9);
    else
      std::copy(dq, dq + 9, d + k * 9);
    const float* o = offsets + k * 3;
    for (int i = 0; i < 3; ++i)
      p[k * 3 + i] = p[q * 3 + i] + dq[i * 3] * o[0] + dq[i * 3 + 1] * o[1] + dq[i * 3 + 2] * o[2];
  }
}

void fk_frame_backward(const float* offsets, const bool* present, const float* l, const float* d,
                       float* gd, float* gp, float* gl, float* gh) {
  std::fill(gl, gl + kCanonCount * 9, 0.0f);
  for (int k = kCanonCount - 1; k >= 1; --k) { // children before parents
    const int q = kCanonParent[k];
    const float* o = offsets + k * 3;
    const float* g = gp + k * 3;
    for (int i = 0; i < 3; ++i) {
      gp[q * 3 + i] += g[i];
      for (int j = 0; j < 3; ++j)
        gd[q * 9 + i * 3 + j] += g[i] * o[j];
    }
    if (present[k]) {
      add_mul33_bt(gd + k * 9, l + k * 9, gd + q * 9); // dL/dD_q += dL/dD_k L_k^T
      mul33_at(d + q * 9, gd + k * 9, gl + k * 9);     // dL/dL_k = D_q^T dL/dD_k
    } else {
      for (int i = 0; i < 9; ++i)
        gd[q * 9 + i] += gd[k * 9 + i];
    }
  }
  std::copy(gd, gd + 9, gl);
  std::copy(gp, gp + 3, gh);
}

namespace {

// Canonical FK as one autograd node: the same recursion as canon_fk_ops (and canon_fk in
// canon_rig.cpp), in plain loops over frames and joints, with the analytic reverse pass.
// At batch 1 this replaces ~60 small ops and their backward nodes.
struct CanonFkFunction : public torch::autograd::Function<CanonFkFunction> {
  static torch::autograd::variable_list forward(torch::autograd::AutogradContext* ctx,
                                                const Tensor& local_in, const Tensor& hips_in,
                                                const TorchRig* rig) {
    Tensor local = local_in.contiguous(), hips = hips_in.contiguous();
    const int64_t N = local.size(0);
    Tensor rot = torch::empty({N, kCanonCount, 3, 3}, f32());
    Tensor pos = torch::empty({N, kCanonCount, 3}, f32());
    const float* L = local.data_ptr<float>();
    const float* H = hips.data_ptr<float>();
    const float* O = rig->offsets.data_ptr<float>();
    const bool* present = rig->present.data_ptr<bool>();
    float* D = rot.data_ptr<float>();
    float* P = pos.data_ptr<float>();
    for (int64_t n = 0; n < N; ++n)
      fk_frame_forward(O, present, L + n * kCanonCount * 9, H + n * 3, D + n * kCanonCount * 9,
                       P + n * kCanonCount * 3);
    ctx->save_for_backward({local, rot});
    ctx->saved_data["offsets"] = rig->offsets;
    ctx->saved_data["present"] = rig->present;
    return {rot, pos};
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grad) {
    auto saved = ctx->get_saved_variables();
    const Tensor& local = saved[0];
    const Tensor& rot = saved[1];
    const Tensor offsets = ctx->saved_data["offsets"].toTensor();
    const Tensor present_t = ctx->saved_data["present"].toTensor();
    const int64_t N = local.size(0);
    Tensor gD = grad[0].defined() ? grad[0].contiguous().clone()
                                  : torch::zeros({N, kCanonCount, 3, 3}, f32());
    Tensor gP =
        grad[1].defined() ? grad[1].contiguous().clone() : torch::zeros({N, kCanonCount, 3}, f32());
    Tensor gL = torch::zeros_like(local);
    Tensor gH = torch::empty({N, 3}, f32());
    const float* L = local.data_ptr<float>();
    const float* D = rot.data_ptr<float>();
    const float* O = offsets.data_ptr<float>();
    const bool* present = present_t.data_ptr<bool>();
    float* gd = gD.data_ptr<float>();
    float* gp = gP.data_ptr<float>();
    float* gl = gL.data_ptr<float>();
    float* gh = gH.data_ptr<float>();
    for (int64_t n = 0; n < N; ++n)
      fk_frame_backward(O, present, L + n * kCanonCount * 9, D + n * kCanonCount * 9,
                        gd + n * kCanonCount * 9, gp + n * kCanonCount * 3,
                        gl + n * kCanonCount * 9, gh + n * 3);
    return {gL, gH, Tensor()};
  }
};

} // namespace

CanonFk canon_fk(const TorchRig& rig, const Tensor& local, const Tensor& hips) {
  if (local.dim() != 4 || local.size(1) != kCanonCount || hips.dim() != 2 ||
      hips.size(0) != local.size(0))
    throw Error("canon_fk: local [N, 22, 3, 3] and hips [N, 3] expected");
  auto out = CanonFkFunction::apply(local.to(torch::kFloat32), hips.to(torch::kFloat32), &rig);
  return {out[0], out[1]};
}

CanonFk canon_fk_ops(const TorchRig& rig, const Tensor& local_in, const Tensor& hips) {
  static const Tensor eye = torch::eye(3, f32());
  Tensor local = rig.all_present
                     ? local_in
                     : torch::where(rig.present.view({kCanonCount, 1, 1}), local_in, eye);
  std::vector<Tensor> rots, poss;
  rots.reserve(rig.level_joints.size());
  poss.reserve(rig.level_joints.size());
  Tensor rot = local.index_select(1, rig.level_joints[0]); // the hips
  Tensor pos = hips.unsqueeze(1);
  rots.push_back(rot);
  poss.push_back(pos);
  for (size_t l = 1; l < rig.level_joints.size(); ++l) {
    Tensor pr = rot.index_select(1, rig.level_parent[l]);
    Tensor pp = pos.index_select(1, rig.level_parent[l]);
    rot = torch::matmul(pr, local.index_select(1, rig.level_joints[l]));
    pos = pp + torch::matmul(pr, rig.level_offsets[l]).squeeze(-1);
    rots.push_back(rot);
    poss.push_back(pos);
  }
  CanonFk out;
  out.rot = torch::cat(rots, 1).index_select(1, rig.level_order_inverse);
  out.pos = torch::cat(poss, 1).index_select(1, rig.level_order_inverse);
  return out;
}

SkinRows skin_rows(const TorchRig& rig, const Tensor& vertices) {
  SkinRows r;
  r.rows = rig.skin.index_select(0, vertices);
  r.konst = rig.skin_const.index_select(0, vertices);
  return r;
}

SkinRows skin_rows_all(const TorchRig& rig) {
  return {rig.skin, rig.skin_const};
}

Tensor canon_skin(const CanonFk& fk, const SkinRows& rows) {
  const int64_t N = fk.rot.size(0);
  Tensor m = torch::cat({fk.rot.transpose(-1, -2).reshape({N, 3 * kCanonCount, 3}), fk.pos}, 1);
  return torch::matmul(rows.rows, m) + rows.konst;
}

// ---- terms --------------------------------------------------------------------------------

ContactPairs
ContactPairs::build(const std::vector<std::vector<std::pair<uint32_t, uint32_t>>>& pairs, int S) {
  ContactPairs c;
  c.frames = int(pairs.size());
  std::vector<int64_t> first, second, frame;
  c.inv_count = torch::zeros({c.frames}, f32());
  for (int n = 0; n < c.frames; ++n) {
    for (auto [i, j] : pairs[n]) {
      if (i >= uint32_t(S) || j >= uint32_t(S)) throw Error("contact vertex out of range");
      first.push_back(int64_t(n) * S + i);
      second.push_back(int64_t(n) * S + j);
      frame.push_back(n);
    }
    if (!pairs[n].empty()) c.inv_count[n] = 1.0f / float(pairs[n].size());
  }
  c.first = index_tensor(first);
  c.second = index_tensor(second);
  c.frame = index_tensor(frame);
  return c;
}

Tensor e_j2j(const Tensor& verts, const ContactPairs& pairs) {
  const int64_t N = verts.size(0);
  if (pairs.first.numel() == 0) return torch::zeros({N}, f32());
  Tensor v = verts.reshape({-1, 3});
  Tensor sq = (v.index_select(0, pairs.first) - v.index_select(0, pairs.second)).pow(2).sum(1);
  if (N == 1) return sq.sum().view({1}) * pairs.inv_count;
  return torch::zeros({N}, f32()).index_add(0, pairs.frame, sq) * pairs.inv_count;
}

Tensor e_int(const TorchRig& rig, const Tensor& verts, const PenetrationPairs& pairs) {
  return e_int_raw(rig.height > 0 ? verts * (1.0 / rig.height) : verts, pairs);
}

Tensor e_int_raw(const Tensor& verts, const PenetrationPairs& pairs) {
  if (int64_t(pairs.pairs.size()) != verts.size(0) || pairs.weights.size() != pairs.pairs.size())
    throw Error("E_int: one pair list and one weight list per frame expected");
  bool any = false;
  for (size_t n = 0; n < pairs.pairs.size(); ++n) {
    if (pairs.weights[n].size() * 2 != pairs.pairs[n].size())
      throw Error("E_int: one weight per triangle pair expected");
    any |= !pairs.pairs[n].empty();
  }
  if (!any) return torch::zeros({verts.size(0)}, f32());
  bool need_grad = torch::GradMode::is_enabled() && verts.requires_grad();
  return ConeFieldFunction::apply(verts, &pairs, need_grad);
}

namespace {
// The canonical indices of kFootCanonJoints, as an index tensor.
const Tensor& foot_joint_index() {
  static const Tensor idx = [] {
    std::vector<int64_t> v;
    for (Canon c : kFootCanonJoints)
      v.push_back(ci(c));
    return index_tensor(v);
  }();
  return idx;
}

// E_foot with the foot joints' displacement measured from `from` [N, 4, 3].
// `velocity_scale` [N] multiplies the displacement's square (undefined: 1).
Tensor e_foot_from(const TorchRig& rig, const Tensor& pos, const Tensor& from, const Tensor& flags,
                   const Tensor& velocity_scale = {}) {
  Tensor p = pos.index_select(1, foot_joint_index());
  Tensor vel = p - from;
  Tensor y = p.select(-1, 1) - rig.foot_level;
  Tensor v2 = vel.pow(2).sum(-1);
  if (velocity_scale.defined()) v2 = v2 * velocity_scale.unsqueeze(-1);
  return ((v2 + y.pow(2)) * flags).sum(-1) / rig.height;
}
} // namespace

Tensor e_foot(const TorchRig& rig, const Tensor& pos, const Tensor& prev_pos, const Tensor& flags) {
  return e_foot_from(rig, pos, prev_pos.index_select(1, foot_joint_index()), flags);
}

Tensor e_foot(const TorchRig& rig, const Tensor& pos, const Tensor& prev_pos,
              const FrameConstants& k) {
  Tensor prev = prev_pos.index_select(1, foot_joint_index());
  if (!k.foot_anchored.defined())
    return e_foot_from(rig, pos, prev, k.foot_flags, k.foot_velocity_scale);
  Tensor from = prev + k.foot_anchored.unsqueeze(-1) * (k.foot_anchor - prev);
  return e_foot_from(rig, pos, from, k.foot_flags, k.foot_velocity_scale);
}

std::array<float, kCanonCount> weak_rotation_factors(double torso) {
  std::array<float, kCanonCount> f;
  f.fill(1.0f);
  for (Canon t : kTorsoJoints)
    f[ci(t)] = float(torso);
  return f;
}

Tensor e_weak_rotation(const TorchRig& rig, const Tensor& local_b, const Tensor& local_a,
                       double torso) {
  Tensor d = (local_b - local_a).pow(2).sum({-1, -2});
  if (torso == 1) return rig.all_present ? d.sum(-1) : (d * rig.present_weight).sum(-1);
  const std::array<float, kCanonCount> f = weak_rotation_factors(torso);
  Tensor weight = torch::tensor(std::vector<float>(f.begin(), f.end()));
  if (!rig.all_present) weight = weight * rig.present_weight;
  return (d * weight).sum(-1);
}

Tensor e_weak_root(const Tensor& root_velocity_b, const Tensor& root_velocity_a) {
  return (root_velocity_b - root_velocity_a).pow(2).sum(-1);
}

Tensor weak_root_target(const FrameConstants& k, const Tensor& prev_hips, double pull) {
  if (pull == 0) return k.root_velocity;
  return k.root_velocity + (k.copy_hips - prev_hips - k.root_velocity) * pull;
}

Tensor e_ee(const TorchRig& rig, const Tensor& pos, const Tensor& prev_pos,
            const Tensor& source_ee) {
  static const Tensor idx = [] {
    std::vector<int64_t> v;
    for (Canon c : kEnergyEndEffectors)
      v.push_back(ci(c));
    return index_tensor(v);
  }();
  Tensor vel = (pos.index_select(1, idx) - prev_pos.index_select(1, idx)) / rig.height;
  return (vel - source_ee).pow(2).sum({-1, -2});
}

Tensor e_full(const Terms& t, const EnergyWeights& w) {
  Tensor sum;
  auto add = [&](const Tensor& x, double weight) {
    if (!x.defined() || weight == 0) return;
    Tensor y = weight == 1 ? x : x * weight;
    sum = sum.defined() ? sum + y : y;
  };
  add(t.j2j, w.lambda);
  add(t.penetration, w.beta);
  add(t.foot, w.gamma);
  add(t.weak_rotation, w.rho);
  add(t.weak_root, w.root_weight);
  add(t.ee, w.omega);
  if (!sum.defined()) throw Error("E_full: no term given");
  return sum;
}

FrameConstants FrameConstants::build(const std::vector<const FrameInputs*>& inputs) {
  FrameConstants c;
  const int64_t N = int64_t(inputs.size());
  std::vector<CanonPose> ref;
  ref.reserve(N);
  c.root_velocity = torch::empty({N, 3}, f32());
  c.copy_hips = torch::empty({N, 3}, f32());
  c.ee_velocity = torch::empty({N, 4, 3}, f32());
  c.foot_flags = torch::empty({N, 4}, f32());
  c.foot_anchored = torch::empty({N, 4}, f32());
  c.foot_anchor = torch::empty({N, 4, 3}, f32());
  c.foot_velocity_scale = torch::empty({N}, f32());
  float* rv = c.root_velocity.data_ptr<float>();
  float* ch = c.copy_hips.data_ptr<float>();
  float* ee = c.ee_velocity.data_ptr<float>();
  float* ff = c.foot_flags.data_ptr<float>();
  float* fa = c.foot_anchored.data_ptr<float>();
  float* fp = c.foot_anchor.data_ptr<float>();
  float* fv = c.foot_velocity_scale.data_ptr<float>();
  for (int64_t n = 0; n < N; ++n) {
    const FrameInputs& in = *inputs[n];
    ref.push_back(in.source.reference);
    fv[n] = in.foot_velocity_scale;
    for (int j = 0; j < 3; ++j) {
      rv[n * 3 + j] = in.source.root_velocity[j];
      ch[n * 3 + j] = in.source.reference.hips[j];
    }
    for (int e = 0; e < 4; ++e)
      for (int j = 0; j < 3; ++j)
        ee[(n * 4 + e) * 3 + j] = in.source.ee_velocity[e][j];
    for (int f = 0; f < 4; ++f) {
      ff[n * 4 + f] = in.foot_contact[f] ? 1.0f : 0.0f;
      const bool anchored = in.foot_contact[f] && in.foot_anchored[f];
      fa[n * 4 + f] = anchored ? 1.0f : 0.0f;
      for (int j = 0; j < 3; ++j)
        fp[(n * 4 + f) * 3 + j] = anchored ? in.foot_anchor[f][j] : 0.0f;
    }
  }
  c.reference_rot = pose_rotations(ref);
  return c;
}

} // namespace tactile::energy
