// `tactile bench network`: frames/s of the network methods on a 10k-vertex target (a generated
// `average` source performing the generated hands-on-hips motion, onto a generated `bulky`
// target, as `bench retarget`), with a breakdown of what ESO's time goes to: the plain decode,
// ESO without E_int (no collision detection), ESO with one detection per frame, and the
// default (re-detection every 10 steps).
#include "app/bench.h"
#include "engine/core/files.h"
#include "engine/generator/body_params.h"
#include "engine/generator/character.h"
#include "engine/generator/motions.h"
#include "retarget/pipeline/retargeter.h"
#include "retarget/torch/network.h"

#include <chrono>
#include <filesystem>

namespace tactile::bench {
namespace {

void bench_network(const Options& o, Report& r) {
  gen::CharacterOptions co;
  co.vertices = o.quick ? 4000 : 10000;
  Character source = gen::make_character(gen::body_preset("average"), co);
  source.source_path = "generated average";
  Character target = gen::make_character(gen::body_preset("bulky"), co);
  target.source_path = "generated bulky";
  Motion motion = gen::make_motion(source, "hands-on-hips").motion;
  const int frames = o.quick ? 20 : motion.frames;
  r.note("source: generated average, " + std::to_string(source.mesh.vertex_count()) +
         " vertices, motion hands-on-hips, " + std::to_string(frames) + " frames");
  r.note("target: generated bulky, " + std::to_string(target.mesh.vertex_count()) + " vertices");

  std::string weights = default_network_weights();
  std::string temp;
  if (!std::filesystem::exists(weights)) {
    temp = (std::filesystem::temp_directory_path() / "tactile-bench-network.bin").string();
    write_initial_network(temp, NetworkArchitecture{}, 1);
    weights = temp;
    r.note("no bundled weights: untrained weights of the default architecture (same cost)");
  }
  NetworkInfo info = read_network_info(weights);
  r.note("network: " + info.architecture.describe() + ", " + std::to_string(info.parameters) +
         " parameters");

  Retargeter rt(source, motion, target);
  std::vector<FrameInputs> in;
  std::vector<SourceFrame> sf = source_frames(rt.source_rig(), rt.target_rig(), rt.source_poses());
  for (int t = 0; t < frames; ++t) {
    FrameInputs fi;
    fi.source = sf[t];
    for (const auto& p : rt.target_pairs()[t])
      fi.contacts.emplace_back(p.a, p.b);
    for (int j = 0; j < 4; ++j)
      fi.foot_contact[j] = rt.contacts().feet.flags[t][j] != 0;
    in.push_back(fi);
  }

  auto fps_of = [&](NetworkRetargeter& net, const RetargetSettings& s, int runs) {
    std::vector<double> fps;
    for (int i = 0; i < std::max(1, runs); ++i) {
      auto t0 = std::chrono::steady_clock::now();
      net.run(rt.source_poses(), in, motion.fps, s);
      double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      fps.push_back(frames / sec);
    }
    return median(fps);
  };
  double load_ms = 0;
  std::unique_ptr<NetworkRetargeter> net;
  load_ms = median_ms(1, [&] {
    net = std::make_unique<NetworkRetargeter>(weights, rt.source_rig(), target, rt.target_rig());
  });
  r.add("setup_ms", load_ms, "ms", "load the weights, PointNet code of the target, detector");

  RetargetSettings s;
  s.method = Method::Network;
  r.add("network_fps", fps_of(*net, s, o.runs), "frames/s", "network (plain decode)");
  s.method = Method::NetworkIk;
  r.add("network_ik_fps", fps_of(*net, s, o.runs), "frames/s", "network + SAN foot IK");

  s.method = Method::NetworkEso;
  s.iterations = 30;
  const int eso_runs = std::max(1, o.runs / 2);
  // The geodesic table is built on first use: do it outside the timing.
  net->run(rt.source_poses(), std::vector<FrameInputs>(in.begin(), in.begin() + 1), motion.fps, s);
  r.add("network_eso_fps", fps_of(*net, s, eso_runs), "frames/s",
        "network+eso, N = 30, collisions re-detected every 10 steps (default)");
  // One ESO variant: its own retargeter, the first frame outside the timing (geodesic table).
  auto variant = [&](const char* key, const EsoOptions& eo, const std::string& what) {
    NetworkRetargeter v(weights, rt.source_rig(), target, rt.target_rig(), nullptr, eo);
    v.run(rt.source_poses(), std::vector<FrameInputs>(in.begin(), in.begin() + 1), motion.fps, s);
    r.add(key, fps_of(v, s, eso_runs), "frames/s", what);
  };
  EsoOptions once;
  once.redetect_every = 0;
  variant("network_eso_detect_once_fps", once,
          "network+eso, N = 30, one collision detection per frame");
  EsoOptions last;
  last.keep_best = false;
  variant("network_eso_last_iterate_fps", last,
          "network+eso, N = 30, the last iterate decoded (no detection after the last step)");
  EsoOptions skip;
  skip.skip_inactive_frames = true;
  variant("network_eso_skip_inactive_fps", skip,
          "network+eso, N = 30, no steps on frames without contacts or penetrations");
  for (bool fused : {true, false}) {
    // What the plain steps replaced: LibTorch autograd through the decoder, with the fused
    // energy node or with the op-based energy (~50 ops).
    EsoOptions eo;
    eo.plain_steps = false;
    eo.fused_energy = fused;
    variant(fused ? "network_eso_autograd_fps" : "network_eso_autograd_op_energy_fps", eo,
            std::string("network+eso, N = 30, LibTorch autograd steps, E_full ") +
                (fused ? "as one fused node" : "from the op-based terms"));
  }
  RetargetSettings no_int = s;
  no_int.weights.beta = 0;
  r.add("network_eso_no_int_fps", fps_of(*net, no_int, eso_runs), "frames/s",
        "network+eso, N = 30, without E_int (no collision detection, contact vertices only)");
  // What ESO achieves: mean E_full(t) of the plain decode and after the N steps (each frame's
  // own collision pairs), online frame by frame, for both step rules: Adam at the default
  // alpha, plain gradient descent at 0.01 (at Adam's 0.1 its raw gradient steps contort the
  // body within a few steps, and the detections of those poses take minutes).
  for (EsoSolver solver : {EsoSolver::Adam, EsoSolver::GradientDescent}) {
    EsoOptions eo;
    eo.solver = solver;
    NetworkRetargeter one(weights, rt.source_rig(), target, rt.target_rig(), nullptr, eo);
    RetargetSettings es = s;
    es.iterations = 30;
    if (solver == EsoSolver::GradientDescent) es.step = 0.01;
    // One frame first: the geodesic table is built on the first detection, outside the figures.
    one.run(rt.source_poses(), std::vector<FrameInputs>(in.begin(), in.begin() + 1), motion.fps,
            es);
    one.reset(motion.fps);
    double before = 0, after = 0, detect = 0, forward = 0, backward = 0;
    for (int t = 0; t < frames; ++t) {
      one.step(rt.source_poses()[t], in[t], es, true);
      const EsoFrameStats& st = one.last_eso_stats();
      before += st.energy_start;
      after += st.energy_end;
      detect += st.detect_seconds, forward += st.forward_seconds, backward += st.backward_seconds;
    }
    const char* name = solver == EsoSolver::Adam ? "adam" : "gd";
    if (solver == EsoSolver::Adam) {
      // Where an ESO frame's time goes.
      r.add("eso_detect_ms", 1e3 * detect / frames, "ms/frame",
            "collision detection + active set, per frame (at steps 0, 10, 20 and after the last, "
            "to pick the best iterate)");
      r.add("eso_forward_ms", 1e3 * forward / frames, "ms/frame",
            "30 decoder steps + FK + skinning of the active vertices + E_full, per frame");
      r.add("eso_backward_ms", 1e3 * backward / frames, "ms/frame",
            "30 backward passes + Adam updates, per frame");
    }
    r.add(std::string("eso_") + name + "_energy_before", before / frames, "E_full",
          "mean E_full(t) of the plain decode (the first ESO evaluation)");
    r.add(
        std::string("eso_") + name + "_energy_after", after / frames, "E_full",
        std::string("mean E_full(t) of the decoded (best) iterate after 30 ESO steps, ") +
            (solver == EsoSolver::Adam ? "Adam (default)" : "plain gradient descent (Eq. 10-11)") +
            ", alpha " + std::to_string(step_of(es)));
  }
  if (!temp.empty()) std::filesystem::remove(temp);
}

} // namespace

TACTILE_BENCH_AREA("network", "frames/s of network and network+eso on a 10k-vertex target",
                   bench_network);

} // namespace tactile::bench
