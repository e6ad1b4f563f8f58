// LibTorch side of the geometry-conditioned RNN (see network.h for the model in prose): the
// module, the weights file, and the per-frame pieces the training loop (train.cpp) and
// inference (eso.cpp) share: conditioning on a target, one decoder step, and turning the heads'
// outputs into local rotations and a root velocity.
//
// INTERNAL: include only from retarget/torch/*.cpp (it pulls in <torch/torch.h>).
#pragma once

#include "retarget/torch/energy_torch.h"
#include "retarget/torch/network.h"
#include "retarget/torch/network_features.h"

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include <map>
#include <string>
#include <vector>

namespace tactile::net {

using torch::Tensor;

struct RetargetNetImpl : torch::nn::Module {
  explicit RetargetNetImpl(const NetworkArchitecture& a);

  NetworkArchitecture arch;
  torch::nn::GRU encoder{nullptr};
  std::vector<torch::nn::GRUCell> decoder;
  torch::nn::Linear point1{nullptr}, point2{nullptr}, point3{nullptr}, geometry{nullptr};
  torch::nn::Linear rotation_head{nullptr}, root_head{nullptr};
  Tensor source_mean, source_std; ///< buffers [kSourceFeatures]

  int condition_size() const { return kSkeletonFeatures + arch.geometry_code; }
  /// (x - mean) / std over the last dimension (kSourceFeatures channels).
  Tensor normalize_source(const Tensor& x) const;
  /// The same for the kPreviousFeatures channels of the decoder's previous-output input.
  Tensor normalize_previous(const Tensor& x) const;
  /// PointNet: points [..., P, kPointFeatures] -> code [..., geometry_code].
  Tensor geometry_code(const Tensor& points);
  /// Whole-sequence encoder: normalised features [B, T, kSourceFeatures] -> [B, T, H_enc];
  /// `state` (optional in/out) is the GRU hidden state [layers, B, H_enc].
  Tensor encode(const Tensor& features, Tensor* state = nullptr);
  /// One decoder step: h_enc [B, H_enc], condition [B, condition_size()], previous
  /// [B, kPreviousFeatures] (normalised); `hidden` (decoder_layers tensors [B, H_dec], updated).
  /// Returns the heads' outputs: rotation [B, 22 * 6] and root [B, 3].
  std::pair<Tensor, Tensor> decode(const Tensor& h_enc, const Tensor& condition,
                                   const Tensor& previous, std::vector<Tensor>& hidden);
  std::vector<Tensor> initial_decoder_state(int64_t batch) const;
  int64_t parameter_count() const;
};
TORCH_MODULE(RetargetNet);

/// The condition vector of a target: skeleton features and the PointNet code, [condition_size].
Tensor target_condition(RetargetNet& net, const CanonRig& target, const Tensor& points);
/// Point features of a rig as a tensor [V, kPointFeatures].
Tensor point_tensor(const CanonRig& target);

/// One decoded frame.
struct FrameOut {
  Tensor local;         ///< [B, 22, 3, 3] local rotations = reference * R6D(identity + delta)
  Tensor root_velocity; ///< [B, 3] metres per frame = o_A->B + delta * unit
  Tensor previous;      ///< [B, kPreviousFeatures] normalised input of the next decoder step
};
/// reference [B, 22, 3, 3] (theta_A: the copy pose's rotations), source_velocity [B, 3]
/// (o_A->B), unit [B, 1] (velocity_unit of the target at the clip's fps); `correction`
/// (optional, [B, 3] metres per frame) is added to the root velocity (ESO's variable).
FrameOut finish_frame(RetargetNet& net, const Tensor& rotation_head, const Tensor& root_head,
                      const Tensor& reference, const Tensor& source_velocity, const Tensor& unit,
                      const Tensor& correction = {});
/// The decoder's previous-output input for frame 0: the copy pose's rotations, zero velocity.
Tensor initial_previous(RetargetNet& net, const Tensor& reference0);

/// Intra-op threads of LibTorch and of OpenBLAS (process-wide); n <= 0 leaves them.
void set_torch_threads(int n);

/// A loaded weights file.
struct LoadedNetwork {
  RetargetNet net{nullptr};
  NetworkInfo info;
  nlohmann::json training;                  ///< training record
  std::map<std::string, std::string> blobs; ///< extra binary sections (checkpoints)
};
/// Reads, checks and builds (see network.h). Throws tactile::Error naming the file.
LoadedNetwork load_network(const std::string& path);
/// Writes atomically. `blobs` are extra named byte strings (optimizer state in checkpoints).
void save_network(const std::string& path, RetargetNet& net, const nlohmann::json& training,
                  const std::map<std::string, std::string>& blobs = {});

} // namespace tactile::net
