#include "retarget/torch/eso_kernel.h"

#include "engine/core/error.h"

#include <algorithm>
#include <cmath>

namespace tactile::net {
namespace {

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

RowMatrix to_matrix(const Tensor& t) {
  Tensor c = t.detach().to(torch::kFloat32).contiguous();
  return Eigen::Map<const RowMatrix>(c.data_ptr<float>(), c.size(0), c.size(1));
}

Eigen::VectorXf to_vector(const Tensor& t) {
  Tensor c = t.detach().to(torch::kFloat32).contiguous().view({-1});
  return Eigen::Map<const Eigen::VectorXf>(c.data_ptr<float>(), c.numel());
}

float sigmoid(float x) {
  return 1.0f / (1.0f + std::exp(-x));
}

// torch::nn::functional::normalize's denominator: max(|x|, 1e-12).
float norm_of(const float* a) {
  return std::max(std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]), 1e-12f);
}
float dot3(const float* a, const float* b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
void cross3(const float* a, const float* b, float* c) {
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

} // namespace

EsoKernel::EsoKernel(RetargetNet& net) {
  const auto& a = net->arch;
  H_ = a.decoder_hidden;
  z_cols_ = a.encoder_hidden;
  for (auto& cell : net->decoder) {
    Layer l;
    l.w_ih = to_matrix(cell->weight_ih);
    l.w_hh = to_matrix(cell->weight_hh);
    l.b_ih = to_vector(cell->bias_ih);
    l.b_hh = to_vector(cell->bias_hh);
    layers_.push_back(std::move(l));
  }
  if (layers_.empty() || layers_[0].w_ih.cols() < z_cols_)
    throw Error("ESO kernel: decoder layout does not match the architecture");
  w_z_ = layers_[0].w_ih.leftCols(z_cols_);
  w_rot_ = to_matrix(net->rotation_head->weight);
  b_rot_ = to_vector(net->rotation_head->bias);
  w_root_ = to_matrix(net->root_head->weight);
  b_root_ = to_vector(net->root_head->bias);
  if (w_rot_.rows() != kRotationFeatures || w_root_.rows() != 3)
    throw Error("ESO kernel: head sizes do not match the architecture");
  const size_t L = layers_.size();
  h_prev_.resize(L), gh_.resize(L), r_.resize(L), u_.resize(L), n_.resize(L), h_.resize(L);
}

void EsoKernel::begin_frame(const std::vector<Tensor>& hidden, const Tensor& previous,
                            const Tensor& condition, const Tensor& reference,
                            const Tensor& source_velocity, const Tensor& unit) {
  if (hidden.size() != layers_.size())
    throw Error("ESO kernel: one hidden state per decoder layer expected");
  Eigen::VectorXf pc(previous.numel() + condition.numel());
  pc << to_vector(previous), to_vector(condition);
  const Layer& l0 = layers_[0];
  if (pc.size() != l0.w_ih.cols() - z_cols_)
    throw Error("ESO kernel: previous + condition size does not match the decoder input");
  gi0_const_ = l0.w_ih.rightCols(pc.size()) * pc + l0.b_ih;
  for (size_t l = 0; l < layers_.size(); ++l) {
    h_prev_[l] = to_vector(hidden[l]);
    gh_[l] = layers_[l].w_hh * h_prev_[l] + layers_[l].b_hh;
  }
  Tensor ref = reference.detach().contiguous();
  if (ref.numel() != kCanonCount * 9) throw Error("ESO kernel: one frame of reference expected");
  std::copy(ref.data_ptr<float>(), ref.data_ptr<float>() + kCanonCount * 9, reference_);
  Eigen::VectorXf sv = to_vector(source_velocity);
  std::copy(sv.data(), sv.data() + 3, source_velocity_);
  unit_ = to_vector(unit)[0];
}

void EsoKernel::forward(const float* z, const float* d, float* local, float* o) {
  const int H = H_;
  Eigen::Map<const Eigen::VectorXf> zv(z, z_cols_);
  for (size_t l = 0; l < layers_.size(); ++l) {
    Eigen::VectorXf gi = l == 0 ? Eigen::VectorXf(w_z_ * zv + gi0_const_)
                                : Eigen::VectorXf(layers_[l].w_ih * h_[l - 1] + layers_[l].b_ih);
    const Eigen::VectorXf& gh = gh_[l];
    r_[l].resize(H), u_[l].resize(H), n_[l].resize(H), h_[l].resize(H);
    for (int i = 0; i < H; ++i) {
      const float r = sigmoid(gi[i] + gh[i]);
      const float u = sigmoid(gi[H + i] + gh[H + i]);
      const float n = std::tanh(gi[2 * H + i] + r * gh[2 * H + i]);
      r_[l][i] = r, u_[l][i] = u, n_[l][i] = n;
      h_[l][i] = (1 - u) * n + u * h_prev_[l][i];
    }
  }
  const Eigen::VectorXf& top = h_.back();
  Eigen::VectorXf rot = w_rot_ * top + b_rot_;
  Eigen::Vector3f root = w_root_ * top + b_root_;
  for (int i = 0; i < 3; ++i)
    o[i] = source_velocity_[i] + root[i] * unit_ + d[i];
  for (int c = 0; c < kCanonCount; ++c) {
    float a1[3] = {rot[6 * c] + 1, rot[6 * c + 1], rot[6 * c + 2]};
    float* a2 = a2_[c];
    a2[0] = rot[6 * c + 3], a2[1] = rot[6 * c + 4] + 1, a2[2] = rot[6 * c + 5];
    float(&b)[3][3] = b_[c];
    const float n1 = norm_of(a1);
    for (int i = 0; i < 3; ++i)
      b[0][i] = a1[i] / n1;
    const float dp = dot3(b[0], a2);
    float b2p[3];
    for (int i = 0; i < 3; ++i)
      b2p[i] = a2[i] - dp * b[0][i];
    const float n2 = norm_of(b2p);
    for (int i = 0; i < 3; ++i)
      b[1][i] = b2p[i] / n2;
    cross3(b[0], b[1], b[2]);
    a_norm_[c] = n1, b2_norm_[c] = n2, a1_dot_a2_[c] = dp;
    // local = A M, M's columns b1, b2, b3: local[i][j] = sum_k A[i][k] b_j[k].
    const float* A = reference_ + c * 9;
    float* out = local + c * 9;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        out[i * 3 + j] = A[i * 3] * b[j][0] + A[i * 3 + 1] * b[j][1] + A[i * 3 + 2] * b[j][2];
  }
}

void EsoKernel::backward(const float* gl, const float* go, float* gz, float* gd) {
  const int H = H_;
  Eigen::VectorXf g_rot(kRotationFeatures);
  for (int c = 0; c < kCanonCount; ++c) {
    const float* A = reference_ + c * 9;
    const float* g = gl + c * 9;
    const float(&b)[3][3] = b_[c];
    // gM = A^T gL; gb_j[k] = gM[k][j].
    float gb[3][3];
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        gb[j][k] = A[k] * g[j] + A[3 + k] * g[3 + j] + A[6 + k] * g[6 + j];
    float t[3];
    cross3(b[1], gb[2], t); // b3 = b1 x b2
    for (int i = 0; i < 3; ++i)
      gb[0][i] += t[i];
    cross3(gb[2], b[0], t);
    for (int i = 0; i < 3; ++i)
      gb[1][i] += t[i];
    // b2 = b2' / |b2'|
    const float s2 = dot3(b[1], gb[1]);
    float gb2p[3];
    for (int i = 0; i < 3; ++i)
      gb2p[i] = (gb[1][i] - b[1][i] * s2) / b2_norm_[c];
    // b2' = a2 - (b1 . a2) b1
    const float* a2 = a2_[c];
    const float q = dot3(b[0], gb2p);
    float ga2[3];
    for (int i = 0; i < 3; ++i) {
      ga2[i] = gb2p[i] - b[0][i] * q;
      gb[0][i] += -a1_dot_a2_[c] * gb2p[i] - q * a2[i];
    }
    // b1 = a1 / |a1|
    const float s1 = dot3(b[0], gb[0]);
    for (int i = 0; i < 3; ++i) {
      g_rot[6 * c + i] = (gb[0][i] - b[0][i] * s1) / a_norm_[c];
      g_rot[6 * c + 3 + i] = ga2[i];
    }
  }
  Eigen::Vector3f g_root(go[0] * unit_, go[1] * unit_, go[2] * unit_);
  for (int i = 0; i < 3; ++i)
    gd[i] = go[i];
  Eigen::VectorXf gh = w_rot_.transpose() * g_rot + w_root_.transpose() * g_root;
  for (size_t l = layers_.size(); l-- > 0;) {
    Eigen::VectorXf ggi(3 * H);
    const Eigen::VectorXf& hn = gh_[l];
    for (int i = 0; i < H; ++i) {
      const float r = r_[l][i], u = u_[l][i], n = n_[l][i];
      const float gn = gh[i] * (1 - u);
      const float gu = gh[i] * (h_prev_[l][i] - n);
      const float gan = gn * (1 - n * n);
      ggi[2 * H + i] = gan;
      ggi[H + i] = gu * u * (1 - u);
      ggi[i] = gan * hn[2 * H + i] * r * (1 - r);
    }
    if (l > 0) {
      gh = layers_[l].w_ih.transpose() * ggi;
    } else {
      Eigen::Map<Eigen::VectorXf>(gz, z_cols_) = w_z_.transpose() * ggi;
    }
  }
}

} // namespace tactile::net
