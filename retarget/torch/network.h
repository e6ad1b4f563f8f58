// The geometry-conditioned RNN of the paper (3.2) and its encoder-space optimisation (ESO,
// 3.3), behind a torch-free interface for the pipeline, the CLI and the viewer.
//
// The model (retarget/torch/network_model.h holds the LibTorch side):
//  - encoder: a GRU over the source's per-frame features (retarget/torch/network_features.h:
//    canonical local rotations in 6D, hips velocity and height), normalised per channel with
//    statistics stored in the weights file;
//  - geometry: a PointNet (shared per-point MLP, max-pool) over the target's reference-pose
//    vertices (aligned positions over the height + skinning weights per canonical joint):
//    invariant to the vertex count and order;
//  - decoder: a GRU taking the encoded source frame h_enc(t), the previous output's 6D local
//    rotations and root velocity, the target skeleton and the geometry code; linear heads give
//    a 6D rotation per canonical joint, applied on top of the source's rest-aligned rotation
//    (the copy pose: an untrained head starts at the copy baseline), and a root-velocity
//    correction added to the source's leg-scaled velocity; then canonical FK and skinning
//    (energy_torch.h) so E_full sees joints and vertices. Online: frame t uses frames <= t.
//  - ESO: per frame, N = settings.iterations gradient-descent steps of size alpha =
//    settings.step on h_enc(t) and on the frame's root velocity, minimising E_full(t) (only
//    the terms of frame t, with the previous output frame fixed), then the frame is decoded
//    from the updated code (paper Eq. 10-11).
//
// Weights file (see network.cpp): magic, format version, a JSON header (architecture name and
// sizes, tensor table, training record), float32 tensors. Loading a file of another format
// version or architecture throws tactile::Error naming the file.
#pragma once

#include "engine/core/model.h"
#include "engine/core/progress.h"
#include "retarget/canon/canon_rig.h"
#include "retarget/canon/settings.h"
#include "retarget/torch/frame_inputs.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace tactile {

class GeodesicTable;

/// Format version of the weights files this build reads and writes.
constexpr int kNetworkFormatVersion = 1;
/// Name of the architecture (with the feature layout) this build implements.
constexpr const char* kNetworkArchitectureName = "tactile-geometry-rnn-1";

/// Sizes of the model (all stored in the weights file).
struct NetworkArchitecture {
  int encoder_hidden = 256; ///< h_enc size (the ESO variable)
  int encoder_layers = 2;
  int decoder_hidden = 256;
  int decoder_layers = 1;
  int point_hidden = 128; ///< PointNet widths: 64, point_hidden, 2 * point_hidden
  int geometry_code = 64;
  /// Throws tactile::Error on sizes outside [1, 4096] (layers [1, 8]).
  void validate() const;
  std::string describe() const; ///< "encoder GRU 2x256, decoder GRU 1x256, PointNet ..."
  friend bool operator==(const NetworkArchitecture&, const NetworkArchitecture&) = default;
};

/// What a weights file says about itself (read without building the model).
struct NetworkInfo {
  std::string path;
  int format_version = 0;
  std::string architecture_name;
  NetworkArchitecture architecture;
  int64_t parameters = 0;    ///< number of trained numbers
  std::string training_json; ///< the training record (command, steps, losses, data split)
};

/// Reads and checks the header of a weights file. Throws tactile::Error naming the file when
/// it is missing, not a weights file, of another format version or architecture, or corrupt.
NetworkInfo read_network_info(const std::string& path);

/// Writes a network of the given sizes with its initial (untrained, seeded) weights and identity
/// normalisation: the starting point of training, and a network for tests. Its output is close
/// to the copy pose (the heads start near zero). Atomic write; throws tactile::Error.
void write_initial_network(const std::string& path, const NetworkArchitecture& architecture,
                           uint64_t seed);

/// The bundled weights (assets/network/tactile-net.bin in the source tree).
std::string default_network_weights();

/// How ESO steps: plain gradient descent (the paper's Eq. 10-11: x -= alpha dE/dx) or Adam
/// with learning rate alpha (per-coordinate normalised steps, insensitive to the energy's
/// scale; `tactile bench network` reports the mean E_full(t) before and after ESO for both).
enum class EsoSolver { GradientDescent, Adam };

/// Test-time tuning beyond RetargetSettings (iterations = N, step = alpha, weights).
struct EsoOptions {
  EsoSolver solver = EsoSolver::Adam;
  /// Collision pairs are re-detected every this many ESO steps (>= 1); 0 = once per frame;
  /// -1 (default) = the settings' interval, redetect_of(RetargetSettings).
  int redetect_every = -1;
  /// Keep the ESO-updated h_enc(t) as the encoder's state for frame t+1 (the paper leaves it
  /// open); off: the encoder runs on the source alone and only the decoded frame changes.
  /// On, measured on the 18 generated cases (penetration / contact error / position error):
  /// 0.2800 / 0.0127 / 9.8e-5 against 0.3019 / 0.0152 / 1.38e-4 off; shared cases 2.235 /
  /// 0.118 against 2.391 / 0.125.
  bool carry_encoder_state = true;
  /// The first frames of a contact episode (a frame with pairs to hold after one without),
  /// over onset_seconds at the clip's rate (at least 1 frame), take onset_step_factor times
  /// the N steps. Where the hands arrive on the body the frame's energy has several minima
  /// (the hand resting on the hip's surface or sunk in it), the episode's later frames stay in
  /// the one its start reached (the decoder and the carried encoder state keep it), and N steps
  /// from wherever the network's decode lands reached either: hands-on-hips onto bulky, the
  /// bundled file, six copies of it scaled by 0.9997-1.0003 and one rebuilt in centimetres
  /// under a 0.01 node (the same mesh to float rounding) gave penetration 0.13-0.31; with 4x
  /// over 0.1 s 0.15-0.23. Measured (penetration / contact error / foot accuracy / position
  /// error): 18 generated cases 0.1947 / 0.00887 / 0.997 / 5.07e-5 -> 0.1761 / 0.00879 / 0.997
  /// / 5.09e-5; shared 1.8365 / 0.0254 / 0.960 -> 1.8445 / 0.0237 / 0.960; 18 cases on three
  /// body shapes no file holds (README "Unseen shapes") 0.2272 / 0.0127 / 0.990 / 7.10e-5 ->
  /// 0.2070 / 0.0124 / 0.996 / 6.86e-5. 1 = off.
  int onset_step_factor = 4;
  double onset_seconds = 0.1;
  /// Frames whose plain decode has no self-contact pair to hold and no penetrating triangle
  /// pair (the first detection) take no ESO steps: the geometric terms are inactive there and
  /// the decode already minimises the rest (it was trained on the same energy).
  bool skip_inactive_frames = false;
  /// Plain steps: the frame is decoded from the best iterate by its true E_full(t), i.e. the
  /// energy with pairs detected at that very iterate (each re-detection point and, after the
  /// last step, one more detection), as `optimize` does; off (and autograd steps): from the
  /// last iterate. Measured on the 18 generated cases (penetration / contact error / position
  /// error; alpha 0.01 and root step 0.1 then): 0.2541 / 0.0134 / 1.38e-4 against 0.2658 /
  /// 0.0130 / 1.54e-4 off.
  bool keep_best = true;
  /// E_full(t) and its gradient as one autograd node in plain loops (frame_energy.h) instead of
  /// ~50 small torch ops per step; the same values to float precision. Off: the op-based energy.
  bool fused_energy = true;
  /// ESO's steps in plain C++ (retarget/torch/eso_kernel.h: decoder step, heads, 6D and their
  /// hand-written reverse pass, the fused energy, Adam / gradient descent), the same values to
  /// float precision; off: LibTorch autograd (decode, energy, torch::optim::Adam). Plain steps
  /// always use the fused energy (fused_energy only chooses the energy of autograd steps).
  bool plain_steps = true;
  /// Intra-op threads of LibTorch (process-wide; 0 leaves the global setting). 1 is the
  /// measured best: with 2, perf of `tactile eval` showed ~70 % of the samples in OpenMP
  /// spin-waits (the ops of one frame are too small to split; the idle worker spins).
  int threads = 1;
};

/// What the last frame's ESO did.
struct EsoFrameStats {
  int steps = 0;               ///< gradient steps taken
  bool skipped = false;        ///< no steps: inactive frame (EsoOptions::skip_inactive_frames)
  double energy_start = 0;     ///< E_full(t) of the plain decode (pairs of the first detection)
  double energy_end = 0;       ///< E_full(t) after the last step (pairs of the last detection)
  int colliding_pairs = 0;     ///< pairs of the last detection
  int detections = 0;          ///< collision detections (RetargetSettings::redetect apart)
  bool overflowed = false;     ///< a step gave a non-finite pose: the steps stopped before it
  int skinned_vertices = 0;    ///< differentiable skinning subset of the last detection
  double detect_seconds = 0;   ///< collision detection and active-set building
  double forward_seconds = 0;  ///< decoder steps, FK, skinning and E_full of the ESO steps
  double backward_seconds = 0; ///< backward passes and the optimiser's updates
};

/// Retargets with the trained network onto one target (any mesh, any vertex count). Built once
/// per (weights, source rig, target); holds the geometry code, the collision detector and the
/// online state. Not copyable; one instance per thread.
class NetworkRetargeter {
public:
  /// Loads `weights_path` (empty = default_network_weights()). The rigs and the character are
  /// copied. `geodesic` (optional) is a table on target.mesh for the E_int weights of ESO; when
  /// null and needed (geodesic on, strength > 0, ESO), one is built on first use.
  /// Throws tactile::Error on unreadable or mismatched weights (naming the file), a target
  /// without a mesh (the PointNet needs vertices), or a rig that does not match the character.
  NetworkRetargeter(const std::string& weights_path, const CanonRig& source_rig,
                    const Character& target, const CanonRig& target_rig,
                    std::shared_ptr<const GeodesicTable> geodesic = nullptr,
                    const EsoOptions& options = {});
  ~NetworkRetargeter();
  NetworkRetargeter(NetworkRetargeter&&) noexcept;
  NetworkRetargeter& operator=(NetworkRetargeter&&) noexcept;
  NetworkRetargeter(const NetworkRetargeter&) = delete;
  NetworkRetargeter& operator=(const NetworkRetargeter&) = delete;

  /// Whole clip, frames [0, inputs.size()): settings.method Network (plain decode), NetworkEso
  /// (ESO per frame) or NetworkIk (plain decode + the SAN foot fix of retarget/canon/foot_ik.h).
  /// `source_poses` (>= inputs.size() frames) is the source motion on the source rig at `fps`;
  /// inputs[t] are frame t's energy inputs (their `previous` is ignored: the network's own
  /// previous output is used). progress may cancel (throws Cancelled). Throws tactile::Error
  /// on invalid settings, another method, or sizes that do not match.
  std::vector<CanonPose> run(const std::vector<CanonPose>& source_poses,
                             const std::vector<FrameInputs>& inputs, float fps,
                             const RetargetSettings& settings, const ProgressFn& progress = {});

  /// Frame by frame (online): reset() starts a clip at `fps`; step() takes frame t's source
  /// pose and energy inputs (previous ignored) and returns frame t, with ESO when `eso`
  /// (settings.iterations steps of settings.step). Throws tactile::Error before reset().
  void reset(float fps);
  CanonPose step(const CanonPose& source_pose, const FrameInputs& in,
                 const RetargetSettings& settings, bool eso);
  /// Stats of the last frame solved with ESO.
  const EsoFrameStats& last_eso_stats() const;

  /// Geometry code of the target (the PointNet's output), for tests and diagnostics.
  std::vector<float> geometry_code() const;
  const NetworkInfo& info() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The PointNet geometry code of arbitrary points ([count * 25] point features, see
/// network_features.h) with the weights of `weights_path`: for the invariance tests.
std::vector<float> network_geometry_code(const std::string& weights_path,
                                         const std::vector<float>& point_features);

} // namespace tactile
