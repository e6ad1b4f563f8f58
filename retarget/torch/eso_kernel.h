// ESO's inner step in plain C++ (Eigen) with a hand-written reverse pass, for one frame at
// batch 1: the decoder GRU step from h_enc = z, the rotation and root heads, the 6D rotations
// composed with the copy pose, the root velocity with ESO's correction d, and back from
// dE/dlocal, dE/do to dE/dz, dE/dd. Equal to RetargetNet::decode + net::finish_frame to float
// precision (tested against LibTorch autograd).
//
// Why: at batch 1 LibTorch spent ~1 ms per ESO step in op dispatch, autograd bookkeeping and
// OpenBLAS packing each weight matrix for a 1-row product. Within a frame only z and d change:
// the decoder's hidden state of frame t-1, the previous output and the condition are fixed, so
// their part of the first GRU layer's input product is computed once per frame here and each
// step multiplies only the h_enc columns.
//
// INTERNAL: include only from retarget/torch/*.cpp (it pulls in <torch/torch.h>).
#pragma once

#include "retarget/torch/network_model.h"

#include <Eigen/Core>

#include <vector>

namespace tactile::net {

class EsoKernel {
public:
  EsoKernel() = default;
  /// Copies the decoder and head weights of `net` (later changes to the module are not seen).
  explicit EsoKernel(RetargetNet& net);

  int z_size() const { return int(z_cols_); }

  /// Fixes frame t's constants: decoder hidden states of frame t-1 (decoder_layers tensors
  /// [1, H]), the normalised previous output [1, kPreviousFeatures], the condition [1, C],
  /// the copy pose's local rotations reference [1, 22, 3, 3], o_A->B [1, 3], unit [1, 1].
  void begin_frame(const std::vector<Tensor>& hidden, const Tensor& previous,
                   const Tensor& condition, const Tensor& reference, const Tensor& source_velocity,
                   const Tensor& unit);

  /// Decodes with h_enc = z [z_size()] and root correction d [3]: local rotations [22 * 9]
  /// row-major and root velocity o [3]. Keeps what backward() needs.
  void forward(const float* z, const float* d, float* local, float* o);
  /// Reverse pass of the last forward(): gl [22 * 9], go [3] -> gz [z_size()], gd [3].
  void backward(const float* gl, const float* go, float* gz, float* gd);

private:
  using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  using Vector = Eigen::VectorXf;
  struct Layer {
    RowMatrix w_ih, w_hh; // [3H, in], [3H, H]
    Vector b_ih, b_hh;
  };
  std::vector<Layer> layers_;
  RowMatrix w_z_;    // first layer's columns of h_enc, [3H, z]
  RowMatrix w_rot_;  // [132, H]
  Vector b_rot_;     // [132]
  RowMatrix w_root_; // [3, H]
  Vector b_root_;    // [3]
  Eigen::Index z_cols_ = 0;
  int H_ = 0;

  // Frame constants.
  Vector gi0_const_;           // first layer: W_ih[:, z:] [previous, condition] + b_ih
  std::vector<Vector> h_prev_; // per layer
  std::vector<Vector> gh_;     // per layer: W_hh h_prev + b_hh
  float reference_[22 * 9] = {};
  float source_velocity_[3] = {};
  float unit_ = 1;

  // Intermediates of the last forward.
  std::vector<Vector> r_, u_, n_, h_; // per layer: gates and output
  float b_[22][3][3] = {};            // b1, b2, b3 per joint
  float a_norm_[22] = {}, b2_norm_[22] = {}, a1_dot_a2_[22] = {};
  float a2_[22][3] = {};
};

} // namespace tactile::net
