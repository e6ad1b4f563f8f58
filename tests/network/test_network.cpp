// The geometry-conditioned RNN: shapes and invariances of the geometry code, the weights file
// (round trip, version / architecture / shape mismatches, corrupt files), online decoding, and
// ESO lowering E_full(t) on a frame with a forced contact.
#include "engine/core/error.h"
#include "engine/core/files.h"
#include "retarget/canon/canon_rig.h"
#include "retarget/torch/frame_optimizer.h"
#include "retarget/torch/network.h"
#include "retarget/torch/network_features.h"
#include "tests/support.h"
#include "tests/torch/synthetic.h"

#include <algorithm>
#include <cstring>
#include <numeric>
#include <random>

using namespace tactile;
using namespace tactile::test;

namespace {

NetworkArchitecture small_arch() {
  NetworkArchitecture a;
  a.encoder_hidden = 32;
  a.encoder_layers = 2;
  a.decoder_hidden = 32;
  a.decoder_layers = 1;
  a.point_hidden = 16;
  a.geometry_code = 8;
  return a;
}

struct Scene {
  Character source = synthetic_character(1.0f);
  Character target = synthetic_character(0.9f);
  CanonRig srig = build_canon_rig(source, synthetic_map());
  CanonRig trig = build_canon_rig(target, synthetic_map());
  std::vector<CanonPose> poses = synthetic_wave_poses(srig, 12);
  std::vector<FrameInputs> inputs() const {
    std::vector<FrameInputs> in;
    for (const SourceFrame& f : source_frames(srig, trig, poses)) {
      FrameInputs fi;
      fi.source = f;
      in.push_back(fi);
    }
    return in;
  }
};

std::string bytes_of(const std::string& path) {
  auto b = read_file_bytes(path);
  return std::string(b.begin(), b.end());
}

void write_bytes(const std::string& path, const std::string& s) {
  write_file_atomic(path, s.data(), s.size());
}

// Expects loading `path` to throw a tactile::Error naming the file and containing `what`.
void expect_load_error(const std::string& path, const std::string& what) {
  try {
    read_network_info(path);
    FAIL("no error loading " << path);
  } catch (const Error& e) {
    std::string m = e.what();
    INFO(m);
    CHECK(m.find(path) != std::string::npos);
    CHECK(m.find(what) != std::string::npos);
  }
}

double angle_between(const Quat& a, const Quat& b) {
  return a.angularDistance(b);
}

// The scene's inputs with a forced contact at frame t: the two hands must touch (they are
// about 1.5 m apart).
std::vector<FrameInputs> inputs_with_hands_touching(const Scene& s, int t) {
  auto in = s.inputs();
  uint32_t lh = box_vertex(side_box(0, kBoxHand), 0), rh = box_vertex(side_box(1, kBoxHand), 0);
  in[size_t(t)].contacts = {{lh, rh}, {lh + 1, rh + 1}};
  return in;
}

} // namespace

TEST_CASE("geometry code is invariant to vertex order and count", "[network]") {
  TempDir dir;
  const std::string w = dir.file("net.bin");
  write_initial_network(w, small_arch(), 7);
  Scene s;
  std::vector<float> pts = net::point_features(s.trig);
  const int V = int(pts.size() / net::kPointFeatures);
  REQUIRE(V == s.target.mesh.vertex_count());
  std::vector<float> code = network_geometry_code(w, pts);
  REQUIRE(int(code.size()) == small_arch().geometry_code);

  // A random permutation of the vertices.
  std::vector<int> perm(V);
  std::iota(perm.begin(), perm.end(), 0);
  std::mt19937 rng(3);
  std::shuffle(perm.begin(), perm.end(), rng);
  std::vector<float> shuffled(pts.size());
  for (int v = 0; v < V; ++v)
    std::copy_n(pts.begin() + perm[v] * net::kPointFeatures, net::kPointFeatures,
                shuffled.begin() + v * net::kPointFeatures);
  std::vector<float> code2 = network_geometry_code(w, shuffled);
  for (size_t i = 0; i < code.size(); ++i)
    CHECK(code2[i] == Approx(code[i]).margin(1e-6));

  // Every vertex twice (another count, same point set): the max-pool gives the same code.
  std::vector<float> twice = pts;
  twice.insert(twice.end(), pts.begin(), pts.end());
  std::vector<float> code3 = network_geometry_code(w, twice);
  for (size_t i = 0; i < code.size(); ++i)
    CHECK(code3[i] == Approx(code[i]).margin(1e-6));

  // Any count works, down to one point; another shape gives another code.
  std::vector<float> one(pts.begin(), pts.begin() + net::kPointFeatures);
  CHECK(network_geometry_code(w, one).size() == code.size());
  std::vector<float> other =
      net::point_features(build_canon_rig(synthetic_character(1.4f), synthetic_map()));
  for (size_t i = 0; i < other.size(); i += net::kPointFeatures)
    other[i] *= 1.5f; // wider
  std::vector<float> code4 = network_geometry_code(w, other);
  double diff = 0;
  for (size_t i = 0; i < code.size(); ++i)
    diff += std::abs(code4[i] - code[i]);
  CHECK(diff > 1e-4);

  CHECK_THROWS_AS(network_geometry_code(w, {}), Error);
  CHECK_THROWS_AS(network_geometry_code(w, std::vector<float>(7, 0.0f)), Error);
}

TEST_CASE("weights file round trip and mismatch errors", "[network]") {
  TempDir dir;
  const std::string a = dir.file("a.bin"), b = dir.file("b.bin");
  write_initial_network(a, small_arch(), 11);
  write_initial_network(b, small_arch(), 11);
  CHECK(bytes_of(a) == bytes_of(b)); // deterministic for a seed

  NetworkInfo info = read_network_info(a);
  CHECK(info.format_version == kNetworkFormatVersion);
  CHECK(info.architecture_name == kNetworkArchitectureName);
  CHECK(info.architecture == small_arch());
  CHECK(info.parameters > 1000);

  // Another seed, other weights: the geometry code differs; the same file gives the same code.
  write_initial_network(b, small_arch(), 12);
  Scene s;
  std::vector<float> pts = net::point_features(s.trig);
  CHECK(network_geometry_code(a, pts) == network_geometry_code(a, pts));
  CHECK(network_geometry_code(a, pts) != network_geometry_code(b, pts));

  const std::string good = bytes_of(a);
  auto patched = [&](const std::string& from, const std::string& to) {
    std::string s2 = good;
    size_t at = s2.find(from);
    REQUIRE(at != std::string::npos);
    REQUIRE(from.size() == to.size());
    s2.replace(at, from.size(), to);
    return s2;
  };
  const std::string bad = dir.file("bad.bin");

  SECTION("format version") {
    std::string s2 = good;
    uint32_t v = kNetworkFormatVersion + 1;
    std::memcpy(&s2[8], &v, 4);
    write_bytes(bad, s2);
    expect_load_error(bad, "format version");
  }
  SECTION("architecture name") {
    std::string name = kNetworkArchitectureName;
    std::string other = name;
    other.back() = other.back() == '9' ? '8' : '9';
    write_bytes(bad, patched(name, other));
    expect_load_error(bad, "architecture");
  }
  SECTION("sizes that do not match the tensors") {
    write_bytes(bad, patched("\"encoder_hidden\":32", "\"encoder_hidden\":33"));
    try {
      NetworkRetargeter r(bad, s.srig, s.target, s.trig);
      FAIL("loaded a file whose sizes do not match its tensors");
    } catch (const Error& e) {
      std::string m = e.what();
      INFO(m);
      CHECK(m.find(bad) != std::string::npos);
      CHECK(m.find("shape") != std::string::npos);
    }
  }
  SECTION("truncated") {
    write_bytes(bad, good.substr(0, good.size() - 100));
    try {
      NetworkRetargeter r(bad, s.srig, s.target, s.trig);
      FAIL("loaded a truncated file");
    } catch (const Error& e) {
      CHECK(std::string(e.what()).find("truncated") != std::string::npos);
    }
    write_bytes(bad, good.substr(0, 30));
    expect_load_error(bad, "truncated");
  }
  SECTION("not a weights file") {
    write_bytes(bad, "glTF and other things, not weights at all");
    expect_load_error(bad, "not a Tactile network weights file");
    CHECK_THROWS_AS(read_network_info(dir.file("missing.bin")), Error);
  }
}

TEST_CASE("untrained network decodes near the copy pose, online", "[network]") {
  TempDir dir;
  const std::string w = dir.file("net.bin");
  write_initial_network(w, small_arch(), 5);
  Scene s;
  NetworkRetargeter net(w, s.srig, s.target, s.trig);
  RetargetSettings st;
  st.method = Method::Network;
  auto in = s.inputs();
  std::vector<CanonPose> out = net.run(s.poses, in, 30.0f, st);
  REQUIRE(out.size() == s.poses.size());
  std::vector<CanonPose> copy = copy_canon_poses(s.srig, s.trig, s.poses);
  double worst = 0, hips = 0;
  for (size_t t = 0; t < out.size(); ++t) {
    for (int k = 0; k < kCanonCount; ++k)
      worst = std::max(worst, angle_between(out[t].local[k], copy[t].local[k]));
    hips = std::max(hips, double((out[t].hips - copy[t].hips).norm()));
  }
  CHECK(worst < 0.1); // radians: heads start at 1% of their default initialisation
  CHECK(hips < 0.05); // metres over 12 frames
  CHECK(worst > 0);   // but it is a network, not the copy

  // Online: changing frames after t leaves frames <= t unchanged.
  std::vector<CanonPose> changed = s.poses;
  for (size_t t = 7; t < changed.size(); ++t)
    changed[t].local[ci(Canon::LeftForeArm)] = Quat(Eigen::AngleAxisf(1.0f, Vec3::UnitY()));
  std::vector<FrameInputs> in2;
  for (const SourceFrame& f : source_frames(s.srig, s.trig, changed)) {
    FrameInputs fi;
    fi.source = f;
    in2.push_back(fi);
  }
  std::vector<CanonPose> out2 = net.run(changed, in2, 30.0f, st);
  for (int t = 0; t < 7; ++t)
    for (int k = 0; k < kCanonCount; ++k)
      CHECK(out2[t].local[k].coeffs().isApprox(out[t].local[k].coeffs(), 1e-6f));
  CHECK(!out2[8].local[ci(Canon::LeftForeArm)].coeffs().isApprox(
      out[8].local[ci(Canon::LeftForeArm)].coeffs(), 1e-3f));

  // Frame by frame gives the whole-clip result.
  net.reset(30.0f);
  for (size_t t = 0; t < s.poses.size(); ++t) {
    CanonPose p = net.step(s.poses[t], in[t], st, false);
    CHECK(p.hips.isApprox(out[t].hips, 1e-5f));
  }

  // network+ik runs the foot fix on top of the same decode.
  st.method = Method::NetworkIk;
  CHECK(net.run(s.poses, in, 30.0f, st).size() == out.size());
}

TEST_CASE("ESO lowers E_full(t) on a frame with a forced contact", "[network]") {
  TempDir dir;
  const std::string w = dir.file("net.bin");
  write_initial_network(w, small_arch(), 9);
  Scene s;
  const int t = 6;
  auto in = inputs_with_hands_touching(s, t);
  RetargetSettings st;
  st.method = Method::NetworkEso;
  st.iterations = 30;
  st.step = 0.05;

  NetworkRetargeter plain(w, s.srig, s.target, s.trig), eso(w, s.srig, s.target, s.trig);
  plain.reset(30.0f);
  eso.reset(30.0f);
  CanonPose prev;
  for (int f = 0; f < t; ++f) {
    CanonPose a = plain.step(s.poses[f], in[f], st, false);
    CanonPose b = eso.step(s.poses[f], in[f], st, false);
    REQUIRE(a.hips.isApprox(b.hips));
    prev = a;
  }
  CanonPose a = plain.step(s.poses[t], in[t], st, false);
  CanonPose b = eso.step(s.poses[t], in[t], st, true);
  const EsoFrameStats& es = eso.last_eso_stats();
  CHECK(es.steps == 30 * EsoOptions{}.onset_step_factor); // the contact's first frame
  CHECK(es.energy_end < es.energy_start);

  // Scored independently by the energy's own evaluator, with the same previous frame.
  RetargetSettings os = st;
  os.method = Method::Optimize;
  FrameOptimizer scorer(s.target, s.trig, s.srig, os);
  FrameInputs fi = in[t];
  fi.previous = &prev;
  EnergyBreakdown ea = scorer.evaluate(fi, a), eb = scorer.evaluate(fi, b);
  INFO("plain " << ea.total << " (j2j " << ea.j2j << "), eso " << eb.total << " (j2j " << eb.j2j
                << ")");
  CHECK(eb.total < ea.total);
  CHECK(eb.j2j < ea.j2j);
  CHECK(ea.total == Approx(es.energy_start).epsilon(1e-3));
}

TEST_CASE("ESO re-detects collisions at the settings' interval", "[network]") {
  const std::string w = default_network_weights();
  Scene s;
  const int t = 6;
  auto in = inputs_with_hands_touching(s, t);
  // Steps 0, n, 2n, ... below 30, and one more on the last iterate (keep_best).
  for (auto [redetect, detections] : {std::pair{0, 4}, {10, 4}, {5, 7}, {1, 31}, {30, 2}}) {
    RetargetSettings st;
    st.method = Method::NetworkEso;
    st.iterations = 30;
    st.redetect = redetect;
    REQUIRE(redetect_of(st) == (redetect ? redetect : 10));
    EsoOptions plain_onset;
    plain_onset.onset_step_factor = 1; // frame t starts a contact: N steps, not more
    NetworkRetargeter eso(w, s.srig, s.target, s.trig, nullptr, plain_onset);
    eso.reset(30.0f);
    for (int f = 0; f < t; ++f)
      eso.step(s.poses[f], in[f], st, false);
    eso.step(s.poses[t], in[t], st, true);
    INFO("redetect " << redetect);
    CHECK(eso.last_eso_stats().steps == 30);
    CHECK(eso.last_eso_stats().detections == detections);
  }
  RetargetSettings bad;
  bad.method = Method::NetworkEso;
  bad.redetect = -1;
  CHECK_THROWS_WITH(validate(bad), Catch::Contains("redetect"));
}

TEST_CASE("ESO takes more steps over a contact episode's first 0.1 s", "[network]") {
  const std::string w = default_network_weights();
  Scene s;
  // Contacts on frames 2-7 and 10-11: two episodes.
  auto in = s.inputs();
  const auto touching = inputs_with_hands_touching(s, 0)[0].contacts;
  for (int f : {2, 3, 4, 5, 6, 7, 10, 11})
    in[size_t(f)].contacts = touching;
  RetargetSettings st;
  st.method = Method::NetworkEso;
  st.iterations = 5;
  for (float fps : {30.0f, 60.0f}) {
    NetworkRetargeter eso(w, s.srig, s.target, s.trig);
    eso.reset(fps);
    const int onset = int(std::lround(0.1 * fps)); // 3 frames at 30 fps, 6 at 60
    std::vector<int> steps;
    for (int f = 0; f < 12; ++f) {
      eso.step(s.poses[size_t(f)], in[size_t(f)], st, true);
      steps.push_back(eso.last_eso_stats().steps);
    }
    INFO("fps " << fps);
    const int boosted = 5 * EsoOptions{}.onset_step_factor;
    REQUIRE(boosted > 5);
    for (int f = 0; f < 12; ++f) {
      INFO("frame " << f);
      const bool first_episode = f >= 2 && f < 2 + onset && f <= 7;
      const bool second_episode = f >= 10 && f < 10 + onset;
      CHECK(steps[size_t(f)] == (first_episode || second_episode ? boosted : 5));
    }
  }
}

TEST_CASE("ESO decodes its best iterate by the true E_full(t)", "[network]") {
  // Steps so large that Adam overshoots: the last iterate is worse than an earlier one.
  // keep_best (default) decodes the iterate of lowest true energy (pairs detected at it), so
  // ESO never ends above where it started, nor above its last iterate. The bundled network
  // (an untrained one barely moves: its heads start near zero).
  Scene s;
  const int t = 6;
  auto in = inputs_with_hands_touching(s, t);
  const std::string w = default_network_weights();
  int overshoots = 0;
  for (double step : {0.3, 1.0, 3.0, 10.0, 30.0, 100.0, 300.0}) {
    RetargetSettings st;
    st.method = Method::NetworkEso;
    st.iterations = 30;
    st.step = step;
    st.root_step = 0.1;         // the root moves at a tenth of alpha: it overshoots too
    st.weights.root_weight = 1; // the paper's E_weak: at 1000 the root barely moves
    st.weights.torso_weight = 1;
    EsoOptions last_o, best_o;
    last_o.keep_best = false;
    last_o.onset_step_factor = best_o.onset_step_factor = 1; // 30 steps at the contact's onset
    NetworkRetargeter last(w, s.srig, s.target, s.trig, nullptr, last_o),
        best(w, s.srig, s.target, s.trig, nullptr, best_o);
    last.reset(30.0f);
    best.reset(30.0f);
    CanonPose prev;
    for (int f = 0; f < t; ++f) {
      prev = last.step(s.poses[f], in[f], st, false);
      best.step(s.poses[f], in[f], st, false);
    }
    const CanonPose l = last.step(s.poses[t], in[t], st, true);
    const CanonPose b = best.step(s.poses[t], in[t], st, true);
    const EsoFrameStats es = best.last_eso_stats();
    // Both scored by the energy's own evaluator (pairs detected at the pose), same previous.
    RetargetSettings os = st;
    os.method = Method::Optimize;
    os.step = 0; // the scorer only evaluates (optimize's step is capped at 10)
    FrameOptimizer scorer(s.target, s.trig, s.srig, os);
    FrameInputs fi = in[t];
    fi.previous = &prev;
    const double e_last = scorer.evaluate(fi, l).total, e_best = scorer.evaluate(fi, b).total;
    INFO("alpha " << step << ": start " << es.energy_start << ", last iterate " << e_last
                  << ", decoded " << e_best);
    CHECK(e_best == Approx(es.energy_end).epsilon(1e-3));
    CHECK(e_best <= es.energy_start * (1 + 1e-4));
    CHECK(e_best <= e_last * (1 + 1e-4));
    overshoots += e_best < 0.9 * e_last ? 1 : 0;
  }
  CHECK(overshoots > 0); // the case the option is for occurred
}

TEST_CASE("ESO stops before a step that overflows and keeps a finite pose", "[network]") {
  // Plain gradient descent (Eq. 10-11) with an alpha far beyond the energy's scale: the code
  // overflows within a few steps. The steps stop at the last finite iterate.
  Scene s;
  const int t = 6;
  auto in = inputs_with_hands_touching(s, t);
  EsoOptions o;
  o.solver = EsoSolver::GradientDescent;
  RetargetSettings st;
  st.method = Method::NetworkEso;
  st.step = 1e30;
  NetworkRetargeter net(default_network_weights(), s.srig, s.target, s.trig, nullptr, o);
  net.reset(30.0f);
  for (int f = 0; f < t; ++f)
    net.step(s.poses[f], in[f], st, false);
  const CanonPose p = net.step(s.poses[t], in[t], st, true);
  const EsoFrameStats& es = net.last_eso_stats();
  CHECK(es.overflowed);
  CHECK(es.steps < st.iterations);
  CHECK(std::isfinite(es.energy_end));
  CHECK(es.energy_end <= es.energy_start * (1 + 1e-4));
  CHECK(p.hips.allFinite());
  for (const Quat& q : p.local)
    CHECK(q.coeffs().allFinite());
}

TEST_CASE("network refuses bad input", "[network]") {
  TempDir dir;
  const std::string w = dir.file("net.bin");
  write_initial_network(w, small_arch(), 1);
  Scene s;
  Character bare = s.target;
  bare.mesh = Mesh();
  CHECK_THROWS_AS(NetworkRetargeter(w, s.srig, bare, s.trig), Error);
  NetworkRetargeter net(w, s.srig, s.target, s.trig);
  RetargetSettings st;
  st.method = Method::Network;
  auto in = s.inputs();
  CHECK_THROWS_AS(net.step(s.poses[0], in[0], st, false), Error); // before reset()
  net.reset(30.0f);
  in[0].contacts = {{0, 100000}};
  CHECK_THROWS_AS(net.step(s.poses[0], in[0], st, false), Error);
  st.method = Method::Copy;
  CHECK_THROWS_AS(net.run(s.poses, s.inputs(), 30.0f, st), Error);
  st.method = Method::Network;
  CHECK_THROWS_AS(net.run(s.poses, s.inputs(), 0.0f, st), Error);
  std::vector<CanonPose> few(s.poses.begin(), s.poses.begin() + 3);
  CHECK_THROWS_AS(net.run(few, s.inputs(), 30.0f, st), Error);
  NetworkArchitecture bad = small_arch();
  bad.encoder_hidden = 0;
  CHECK_THROWS_AS(write_initial_network(dir.file("x.bin"), bad, 1), Error);
}
