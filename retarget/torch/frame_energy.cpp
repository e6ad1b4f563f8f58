#include "retarget/torch/frame_energy.h"

#include "engine/core/error.h"
#include "retarget/penetration/cone_field.h"

#include <algorithm>
#include <array>
#include <vector>

namespace tactile::energy {
namespace {

constexpr int kJ = kCanonCount;

} // namespace

double frame_energy(const FrameEnergyInputs& in, const float* local, const float* o, float* gl,
                    float* go, FrameEnergyTerms* terms) {
  const TorchRig& rig = *in.rig;
  const FrameConstants& k = *in.k;
  const EnergyWeights& w = in.weights;
  const bool grad = gl != nullptr;
  const float h = rig.height > 0 ? rig.height : 1.0f;

  std::array<float, 3> hips;
  const float* ph = in.prev_hips.data_ptr<float>();
  for (int i = 0; i < 3; ++i)
    hips[i] = ph[i] + o[i];
  std::array<float, kJ * 9> D;
  std::array<float, kJ * 3> P;
  const float* offsets = rig.offsets.data_ptr<float>();
  const bool* present = rig.present.data_ptr<bool>();
  fk_frame_forward(offsets, present, local, hips.data(), D.data(), P.data());

  std::array<float, kJ * 9> gD{};
  std::array<float, kJ * 3> gP{};
  FrameEnergyTerms t;

  // Skinned subset and the geometric terms.
  const ActiveSet* a = in.active;
  const bool use_j2j = a && a->has_contacts && w.lambda != 0;
  const bool use_int = a && a->has_pen && w.beta != 0;
  if (use_j2j || use_int) {
    const int S = a->rows.size();
    const float* R = a->rows.rows.data_ptr<float>();
    const float* K = a->rows.konst.data_ptr<float>();
    // Scratch reused across calls (30 per frame in ESO and optimize): skinned vertices, their
    // height-normalised copy for the cone field, and the gradients of both.
    thread_local std::vector<float> x, gx, xn, gn;
    x.assign(size_t(S) * 3, 0.0f);
    gx.assign(grad ? size_t(S) * 3 : 0, 0.0f);
    for (int s = 0; s < S; ++s) {
      const float* r = R + size_t(s) * kSkinColumns;
      float xs[3] = {K[s * 3], K[s * 3 + 1], K[s * 3 + 2]};
      for (int c = 0; c < kJ; ++c) {
        const float wc = r[3 * kJ + c];
        if (wc == 0) continue;
        const float* d = D.data() + c * 9;
        const float* rc = r + 3 * c;
        for (int i = 0; i < 3; ++i)
          xs[i] +=
              d[i * 3] * rc[0] + d[i * 3 + 1] * rc[1] + d[i * 3 + 2] * rc[2] + wc * P[c * 3 + i];
      }
      std::copy(xs, xs + 3, x.begin() + s * 3);
    }
    if (use_j2j) {
      const int64_t n = a->contacts.first.numel();
      const int64_t* f = a->contacts.first.data_ptr<int64_t>();
      const int64_t* g = a->contacts.second.data_ptr<int64_t>();
      const float inv = a->contacts.inv_count.data_ptr<float>()[0];
      double sum = 0;
      for (int64_t p = 0; p < n; ++p)
        for (int i = 0; i < 3; ++i) {
          const float d = x[f[p] * 3 + i] - x[g[p] * 3 + i];
          sum += double(d) * d;
          if (grad) {
            const float gd = float(2 * w.lambda * inv) * d;
            gx[f[p] * 3 + i] += gd;
            gx[g[p] * 3 + i] -= gd;
          }
        }
      t.j2j = sum * inv;
    }
    if (use_int) {
      const PenetrationPairs& pen = a->pen;
      xn.resize(x.size());
      for (size_t i = 0; i < x.size(); ++i)
        xn[i] = x[i] / h;
      gn.assign(grad ? x.size() : 0, 0.0f);
      ConeFieldInput cf;
      cf.positions = xn.data();
      cf.vertex_count = S;
      cf.triangles = pen.triangles.empty() ? nullptr : pen.triangles.data()->data();
      cf.triangle_count = int(pen.triangles.size());
      cf.pairs = pen.pairs[0].data();
      cf.weights = pen.weights[0].data();
      cf.pair_count = int(pen.pairs[0].size() / 2);
      cf.sigma = pen.sigma;
      // The op-based path rounds E_int to float; so does this one.
      t.penetration = double(float(cone_field_energy(cf, grad ? gn.data() : nullptr)));
      if (grad)
        for (size_t i = 0; i < x.size(); ++i)
          gx[i] += float(w.beta) * gn[i] / h;
    }
    if (grad)
      for (int s = 0; s < S; ++s) {
        const float* r = R + size_t(s) * kSkinColumns;
        const float* g = gx.data() + s * 3;
        if (g[0] == 0 && g[1] == 0 && g[2] == 0) continue;
        for (int c = 0; c < kJ; ++c) {
          const float wc = r[3 * kJ + c];
          if (wc == 0) continue;
          const float* rc = r + 3 * c;
          float* gd = gD.data() + c * 9;
          for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j)
              gd[i * 3 + j] += g[i] * rc[j];
            gP[c * 3 + i] += wc * g[i];
          }
        }
      }
  }

  const float* pp = in.prev_pos.data_ptr<float>();
  if (in.any_foot && w.gamma != 0) {
    const float* flags = k.foot_flags.data_ptr<float>();
    const float* level = rig.foot_level.data_ptr<float>();
    const float* anchored = k.foot_anchored.data_ptr<float>();
    const float* anchor = k.foot_anchor.data_ptr<float>();
    const float vs =
        k.foot_velocity_scale.defined() ? k.foot_velocity_scale.data_ptr<float>()[0] : 1.0f;
    double sum = 0;
    for (int f = 0; f < 4; ++f) {
      if (flags[f] == 0) continue;
      const int c = ci(kFootCanonJoints[f]);
      // Displacement from frame t-1, or from where the joint was planted (FootAnchors).
      const float* from = anchored[f] != 0 ? anchor + f * 3 : pp + c * 3;
      float v[3];
      for (int i = 0; i < 3; ++i)
        v[i] = P[c * 3 + i] - from[i];
      const float y = P[c * 3 + 1] - level[f];
      sum += flags[f] * (vs * (double(v[0]) * v[0] + double(v[1]) * v[1] + double(v[2]) * v[2]) +
                         double(y) * y);
      if (grad) {
        const float s = float(2 * w.gamma) * flags[f] / h;
        for (int i = 0; i < 3; ++i)
          gP[c * 3 + i] += vs * s * v[i];
        gP[c * 3 + 1] += s * y;
      }
    }
    t.foot = sum / h;
  }
  if (w.omega != 0) {
    const float* src = k.ee_velocity.data_ptr<float>();
    double sum = 0;
    for (int e = 0; e < 4; ++e) {
      const int c = ci(kEnergyEndEffectors[e]);
      for (int i = 0; i < 3; ++i) {
        const float d = (P[c * 3 + i] - pp[c * 3 + i]) / h - src[e * 3 + i];
        sum += double(d) * d;
        if (grad) gP[c * 3 + i] += float(2 * w.omega) * d / h;
      }
    }
    t.ee = sum;
  }

  std::array<float, 3> gh{};
  if (grad) {
    fk_frame_backward(offsets, present, local, D.data(), gD.data(), gP.data(), gl, gh.data());
  }
  if (w.rho != 0) {
    const float* A = k.reference_rot.data_ptr<float>();
    const float* pw = rig.present_weight.data_ptr<float>();
    const std::array<float, kCanonCount> factor = weak_rotation_factors(w.torso_weight);
    double sum = 0;
    for (int c = 0; c < kJ; ++c) {
      const float m = (rig.all_present ? 1.0f : pw[c]) * factor[c];
      if (m == 0) continue;
      for (int i = 0; i < 9; ++i) {
        const float d = local[c * 9 + i] - A[c * 9 + i];
        sum += double(m) * d * d;
        if (grad) gl[c * 9 + i] += float(2 * w.rho) * m * d;
      }
    }
    t.weak_rotation = sum;
  }
  {
    const float* src = k.root_velocity.data_ptr<float>();
    const float* copy = k.copy_hips.data_ptr<float>();
    const float pull = float(w.root_pull);
    double sum = 0;
    for (int i = 0; i < 3; ++i) {
      const float target = src[i] + (pull == 0 ? 0.0f : pull * (copy[i] - ph[i] - src[i]));
      const float d = o[i] - target;
      sum += double(d) * d;
      if (grad) go[i] = gh[i] + float(2 * w.root_weight) * d;
    }
    t.weak_root = sum;
  }
  t.total = weighted_total(t, w);
  if (terms) *terms = t;
  return t.total;
}

namespace {

struct FrameEnergyFunction : public torch::autograd::Function<FrameEnergyFunction> {
  static Tensor forward(torch::autograd::AutogradContext* ctx, const Tensor& local_in,
                        const Tensor& o_in, const FrameEnergyInputs* in, FrameEnergyTerms* terms,
                        bool need_grad) {
    Tensor local = local_in.contiguous(), o = o_in.contiguous();
    Tensor gl, go;
    if (need_grad) {
      gl = torch::empty({1, kJ, 3, 3}, torch::kFloat32);
      go = torch::empty({1, 3}, torch::kFloat32);
    }
    const double e = frame_energy(*in, local.data_ptr<float>(), o.data_ptr<float>(),
                                  need_grad ? gl.data_ptr<float>() : nullptr,
                                  need_grad ? go.data_ptr<float>() : nullptr, terms);
    ctx->saved_data["gl"] = gl;
    ctx->saved_data["go"] = go;
    return torch::full({1}, float(e), torch::kFloat32);
  }
  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grad_out) {
    Tensor gl = ctx->saved_data["gl"].toTensor();
    Tensor go = ctx->saved_data["go"].toTensor();
    if (!gl.defined()) return {Tensor(), Tensor(), Tensor(), Tensor(), Tensor()};
    Tensor g = grad_out[0].reshape({1});
    return {gl * g, go * g, Tensor(), Tensor(), Tensor()};
  }
};

} // namespace

Tensor fused_frame_energy(const FrameEnergyInputs& in, const Tensor& local,
                          const Tensor& root_velocity, FrameEnergyTerms* terms) {
  if (!in.rig || !in.k) throw Error("fused_frame_energy: rig and frame constants needed");
  if (local.dim() != 4 || local.size(0) != 1 || local.size(1) != kJ || root_velocity.numel() != 3)
    throw Error("fused_frame_energy: local [1, 22, 3, 3] and root velocity [1, 3] expected");
  if (in.k->reference_rot.size(0) != 1 || in.prev_hips.numel() != 3 ||
      in.prev_pos.numel() != kJ * 3)
    throw Error("fused_frame_energy: one frame of constants expected");
  for (const Tensor* c :
       {&in.prev_hips, &in.prev_pos, &in.k->reference_rot, &in.k->root_velocity, &in.k->ee_velocity,
        &in.k->foot_flags, &in.k->copy_hips, &in.k->foot_anchored, &in.k->foot_anchor})
    if (!c->is_contiguous() || c->scalar_type() != torch::kFloat32)
      throw Error("fused_frame_energy: constants must be contiguous float32");
  const bool need_grad =
      torch::GradMode::is_enabled() && (local.requires_grad() || root_velocity.requires_grad());
  return FrameEnergyFunction::apply(local.to(torch::kFloat32),
                                    root_velocity.to(torch::kFloat32).reshape({1, 3}), &in, terms,
                                    need_grad);
}

} // namespace tactile::energy
