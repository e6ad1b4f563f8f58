// The settings every retargeting method reads: one struct shared by the CLI (`tactile
// retarget` flags), the viewer (its sliders) and the network/ESO code. Plain data, no torch.
#pragma once

#include <string>

namespace tactile {

/// Weights of E_full(t) = lambda E_j2j + beta E_int + gamma E_foot + E_weak + omega E_ee,
/// E_weak = rho sum_j |theta_B - theta_A|^2 + |o_B - o_A->B|^2 (paper Eq. 1-9).
struct EnergyWeights {
  /// self-contact (E_j2j, in m^2: a 1 cm gap costs 1e-4, so the term needs a large weight to
  /// hold contacts against E_int and E_weak; 1000 measured, see README "Choosing the weights")
  double lambda = 1000.0;
  double beta = 1.0; ///< interpenetration (E_int)
  /// foot contact (E_foot, in m^2 per frame like E_j2j: with 1 planted feet slid 2-3 cm over a
  /// standing clip and the body drifted with them; 300 measured, README "Weights": with the slow
  /// root of optimize, 100 let a crouch onto shorter legs lift the feet, KayKit PickUp -> Monk
  /// foot accuracy 0.74, 300: 0.90, 1000: 1.0 but position error 1.65x copy-ik)
  double gamma = 300.0;
  double omega = 1.0; ///< end-effector velocities (E_ee)
  /// joint rotations inside E_weak (10 measured: with 1 the optimiser bent the spine and neck
  /// to help the hands, position error 3.6x higher against the motion authored on the target)
  double rho = 10.0;
  /// kappa in [0, 1], the root term of E_weak: ||o_B - (o_A->B + kappa (h_copy(t) - h_B(t-1) -
  /// o_A->B))||^2. 0 is the paper's term: the root follows the source's scaled velocity and
  /// every frame's correction stays. kappa > 0 is our extension: it pulls the root back towards
  /// the copy's root path h_copy (1, the default: the velocity that lands on it; the term is
  /// then ||h_B(t) - h_copy(t)||^2). With the paper's term ESO at alpha 0.1 let the root drift
  /// about half a metre over the CMU run 16_36 onto bulky (position error against copy 0.146,
  /// kappa 1: 0.0012; README "Root pull and root step").
  double root_pull = 1.0;
  /// weight of E_weak's root term (in m^2 like E_j2j; the paper's E_weak weighs it 1). Our
  /// extension: at 1 a centimetre of root drift costs 1e-4, which nothing priced, and ESO moved
  /// the whole body about 1 cm off the root path to help the hands (18 generated cases: hips
  /// 0.76 cm^2 from the ground truth's on average, 0.06 at 1000, with the same penetration and
  /// contact error; README "Root weight"). 1000 = lambda: a centimetre of root drift costs what
  /// a centimetre of contact gap does.
  double root_weight = 1000.0;
  /// E_weak's rotation weight on the spine chain (Spine, Spine1, Spine2, Neck, Head:
  /// energy::kTorsoJoints) as a multiple of rho; 1 = the paper's uniform term. Our extension: a
  /// degree of spine bend moves the head and both arms as far as a degree at the shoulder moves
  /// one hand, and at 1 ESO bent the chest to help a hand reach, off the ground truth's posture
  /// (18 generated cases: head 0.77 cm^2, shoulders 0.3-0.6 from it on average, copy 0; README
  /// "Torso weight"). The clavicles are not in it: they are how a bulky body's arms get out.
  double torso_weight = 10.0;
  /// E_foot's velocity term against where the foot was planted (FrameInputs::foot_anchor)
  /// rather than against frame t-1 (the paper's Eq. 6): our extension, so a planted foot
  /// cannot skate a millimetre per frame under a pull the per-frame velocity barely prices.
  bool foot_anchor = true;
  double sigma = 0.5;             ///< cone distance field parameter of E_int
  bool geodesic = true;           ///< geodesic weights of Eq. 5 in E_int
  double geodesic_strength = 1.0; ///< 0..1: w = (1 - s) + s * w_geodesic
};

enum class Method { Copy, CopyIk, Optimize, Network, NetworkEso, NetworkIk };

struct RetargetSettings {
  Method method = Method::Copy;
  EnergyWeights weights;
  int iterations = 30; ///< optimiser iterations per frame (optimize) or ESO steps (network+eso)
  /// optimiser step (Adam learning rate) or ESO alpha; 0 = the method's default (step_of())
  double step = 0;
  /// The root velocity's step as a fraction of `step` (metres per frame against radians or the
  /// code's unitless coordinates); 0 = the method's default (root_step_of()).
  double root_step = 0;
  /// Collision pairs of E_int are detected on the current pose every this many optimiser
  /// iterations / ESO steps and held in between; 0 = the method's default (redetect_of()).
  int redetect = 0;
  double fps = 0;              ///< output frame rate; 0 = the source's
  std::string network_weights; ///< path of trained weights; empty = the bundled default
};

/// "copy", "copy-ik", "optimize", "network", "network+eso", "network+ik".
const char* method_name(Method m);
/// Parses a method name; throws tactile::Error listing the known names.
Method parse_method(const std::string& name);
/// The default step of a method: optimize 0.003 (Adam moves every joint by about the step per
/// iteration, gradient or not; 0.01 moved joints the contacts did not need: position error
/// 1.66x copy-ik against 1.42x at 0.003 on the 18 generated cases, root pull 1 and root step
/// 0.1 then), ESO alpha 0.1 (with root step 0.03; measured 2026-12-20 with the shipped network
/// and the feet's anchors, EnergyWeights::foot_anchor; penetration / contact error / position
/// error as a multiple of copy-ik's on the 18 generated cases, then the 6 shared cases'
/// penetration and foot accuracy: alpha 0.02: 0.233 / 0.0112 / 1.73x, 1.968 / 0.954; 0.03:
/// 0.219 / 0.0107 / 1.74x, 1.911 / 0.962; 0.05: 0.215 / 0.0099 / 1.80x, 1.800 / 0.963; 0.1:
/// 0.199 / 0.0089 / 1.77x, 1.677 / 0.961; 0.2: 0.190 / 0.0096 / 2.28x, 1.577 / 0.952. Without
/// the anchors a planted foot crept under the contacts' pull and alpha stayed at 0.02:
/// 0.230 / 0.0111 / 2.78x, 1.974 / 0.954. Those with the first, 3D anchors and kappa 0; the
/// shipped defaults, source-relative horizontal anchors and kappa 1: 0.194 / 0.0088 / 1.85x,
/// 1.665 / 0.969).
double default_step(Method m);
/// The step a run uses: settings.step, or default_step(method) when it is 0.
double step_of(const RetargetSettings& s);
/// The default root-step fraction of a method: optimize 0.003, ESO 0.03. Adam moves the root by
/// about step * fraction per iteration whatever its gradient, and E_j2j's pull on it is strong
/// (lambda 1000) while the paper's root term only compares velocities, so a fast root shifted
/// the whole body to reach contacts and kept the shift. Measured on the 18 generated cases with
/// gamma 100 and the paper's root term (penetration / contact error / position error as a multiple
/// of copy-ik's): optimize 0.1: 0.185 / 0.0123 / 1.62x; 0.05: 0.180 / 0.0105 / 1.48x; 0.03: 0.203
/// / 0.0110 / 1.36x; 0.01: 0.167 / 0.0111 / 1.43x; 0.003: 0.198 / 0.0107 / 1.23x (at gamma 300,
/// the default: 0.003 1.39x, 0.03 1.57x). ESO: 0.03 (default_step above; at alpha 0.1 with
/// anchored feet 0.01: 0.198 / 0.0090 / 1.78x, 0.1: 0.203 / 0.0090 / 1.94x); 0.01 at alpha 0.01
/// doubled network+eso's position error (ESO's root correction undoes the network's drift).
double default_root_step(Method m);
/// The root-step fraction a run uses: settings.root_step, or default_root_step(method).
double root_step_of(const RetargetSettings& s);
/// The default collision re-detection interval of a method, in iterations / ESO steps: 10
/// (ESO every 5, alpha 0.02, anchored feet: 0.230 / 0.0123 / 1.68x, 1.972 / 0.955 against
/// 0.233 / 0.0112 / 1.73x, 1.968 / 0.954 every 10, figures as for default_step).
int default_redetect(Method m);
/// The interval a run uses: settings.redetect, or default_redetect(method) when it is 0.
int redetect_of(const RetargetSettings& s);
/// Iterations between detections in a solve: `override_every` when >= 0 (the optimiser's and
/// ESO's options; 0: once per frame, i.e. s.iterations), else redetect_of(s).
int redetect_interval(int override_every, const RetargetSettings& s);
/// Throws tactile::Error with a clear message on negative weights, zero iterations, NaN, etc.
void validate(const RetargetSettings& s);
/// `s` with the shipped energy weights and solver settings (iterations, steps, re-detection)
/// and the user's choices kept: method, output frame rate, network weights file. The viewer's
/// "Defaults" button.
RetargetSettings with_default_tuning(const RetargetSettings& s);

} // namespace tactile
