// The training loop end to end on the tiny configuration (generated characters, procedural
// contact motions): the loss goes down, the weights load and retarget, checkpoints resume.
// The tiny training is the slow test of this binary (about a minute); find it with
// `ctest -R tiny` or `test_network "[tiny]"`.
#include "engine/core/error.h"
#include "engine/core/files.h"
#include "engine/humanoid/humanoid.h"
#include "retarget/canon/canon_rig.h"
#include "retarget/torch/network.h"
#include "retarget/torch/train.h"
#include "retarget/torch/train_data.h"
#include "retarget/torch/train_pool.h"
#include "tests/support.h"

#include <cmath>

using namespace tactile;
using namespace tactile::test;

TEST_CASE("tiny training: the loss goes down", "[network][train][tiny]") {
  TempDir dir;
  TrainOptions o = tiny_train_options();
  o.out = dir.file("tiny.bin");
  o.csv = dir.file("tiny.csv");
  o.weights.root_pull = 1; // as the shipped weights (assets/network/README.md)
  TrainPool pool = tiny_train_pool(1);
  REQUIRE(pool.targets.size() == 2);
  REQUIRE(pool.sources.size() == 1);
  TrainResult r = train_network(pool.sources, pool.targets, o);
  REQUIRE(r.steps == o.steps);
  const auto& h = r.history;
  REQUIRE(h.size() >= 4);
  for (const auto& e : h) {
    INFO("step " << e.step << " loss " << e.loss << " j2j " << e.j2j << " int " << e.penetration
                 << " foot " << e.foot << " rot " << e.weak_rotation << " root " << e.weak_root
                 << " ee " << e.ee);
    CHECK(std::isfinite(e.loss));
  }
  // The loss on the fixed validation windows (one batch per target) before and after.
  INFO("validation " << r.validation_start << " -> " << r.validation_end);
  CHECK(r.validation_end < 0.8 * r.validation_start);
  CHECK(r.contact_frames > 0); // the procedural motions touch

  // The outputs: weights, checkpoint, CSV.
  NetworkInfo info = read_network_info(o.out);
  CHECK(info.architecture == o.architecture);
  CHECK(info.training_json.find("\"steps_done\":" + std::to_string(o.steps)) != std::string::npos);
  CHECK(info.training_json.find("\"root_pull\":1.0") != std::string::npos);
  CHECK(read_file_text(o.csv).find("step,seconds,loss") == 0);
  CHECK_NOTHROW(read_network_info(o.out + ".ckpt"));

  // The trained weights retarget a source motion (plain and with ESO).
  const TrainSource& src = pool.sources[0];
  const Motion& m = src.motions[0];
  const Character& tgt = pool.targets[1].character;
  CanonRig srig = build_source_rig(src.character, map_humanoid(src.character.skeleton), m);
  CanonRig trig = build_canon_rig(tgt, map_humanoid(tgt.skeleton));
  std::vector<CanonPose> poses = canon_poses_from_motion(src.character.skeleton, srig, m);
  std::vector<FrameInputs> in;
  for (const SourceFrame& f : source_frames(srig, trig, poses)) {
    FrameInputs fi;
    fi.source = f;
    in.push_back(fi);
  }
  in.resize(20);
  NetworkRetargeter net(o.out, srig, tgt, trig);
  RetargetSettings st;
  st.method = Method::Network;
  auto a = net.run(poses, in, m.fps, st);
  st.method = Method::NetworkEso;
  st.iterations = 5;
  auto b = net.run(poses, in, m.fps, st);
  REQUIRE(a.size() == 20);
  REQUIRE(b.size() == 20);
  for (const auto& p : b)
    CHECK(p.hips.allFinite());
}

TEST_CASE("training resumes from its checkpoint", "[network][train]") {
  TempDir dir;
  TrainOptions o = tiny_train_options();
  o.out = dir.file("r.bin");
  o.steps = 4;
  o.log_every = 2;
  o.checkpoint_every = 2;
  o.batch = 2;
  o.clip_frames = 10;
  TrainPool pool = tiny_train_pool(2);
  TrainResult r1 = train_network(pool.sources, pool.targets, o);
  REQUIRE(r1.steps == 4);
  REQUIRE(r1.history.size() == 2);

  o.steps = 6;
  o.resume = true;
  TrainResult r2 = train_network(pool.sources, pool.targets, o);
  CHECK(r2.steps == 6);
  REQUIRE(r2.history.size() == 3);
  CHECK(r2.history[0].step == 2);
  CHECK(r2.history[1].loss == r1.history[1].loss);
  CHECK(r2.history[2].step == 6);
  CHECK(r2.seconds >= r1.seconds);

  // A checkpoint of another architecture is refused, naming the file.
  o.architecture.decoder_hidden += 8;
  try {
    train_network(pool.sources, pool.targets, o);
    FAIL("resumed a checkpoint of another architecture");
  } catch (const Error& e) {
    CHECK(std::string(e.what()).find(o.out + ".ckpt") != std::string::npos);
  }
}

TEST_CASE("contact windows are drawn around self-contact frames", "[network][train]") {
  TrainPool pool = tiny_train_pool(3);
  net::TrainingSet set(pool.sources, pool.targets, EnergyWeights{});
  REQUIRE(set.contact_frames() > 0);
  const int T = 20;
  auto has_contact = [&](std::pair<int, int> w) {
    net::Window win = set.window(w.first, w.second, T, 0);
    for (const auto& c : win.contacts)
      if (!c.empty()) return true;
    return false;
  };
  std::mt19937_64 rng(7);
  int plain = 0;
  for (int i = 0; i < 200; ++i) {
    INFO("draw " << i);
    CHECK(has_contact(set.draw(rng, T, 1.0)));
    plain += has_contact(set.draw(rng, T, 0.0)) ? 1 : 0;
  }
  // Drawn by motion weight alone, some windows miss every contact.
  CHECK(plain < 200);
  TrainOptions o = tiny_train_options();
  o.out = "/tmp/never-written.bin";
  o.contact_windows = 1.5;
  CHECK_THROWS_AS(o.validate(), Error);
}

TEST_CASE("training refuses bad options", "[network][train]") {
  TrainOptions o = tiny_train_options();
  o.out = "/tmp/never-written.bin";
  o.steps = 0;
  o.minutes = 0;
  CHECK_THROWS_AS(o.validate(), Error);
  o.steps = 5;
  o.batch = 0;
  CHECK_THROWS_AS(o.validate(), Error);
  o.batch = 2;
  o.weights.beta = -1;
  CHECK_THROWS_AS(o.validate(), Error);
  o.weights.beta = 1;
  o.out.clear();
  CHECK_THROWS_AS(o.validate(), Error);
  o.out = "/nonexistent-folder/x.bin";
  CHECK_THROWS_AS(train_network({}, {}, o), Error);
}

TEST_CASE("the training pool never reads the clips reserved for evaluation", "[network][train]") {
  CHECK(is_held_out_clip("characters/gdquest_mannequiny/mannequiny-0.3.0.glb", "idle"));
  CHECK(is_held_out_clip("characters/cesium_man/CesiumMan.glb", "clip 0"));
  CHECK_FALSE(is_held_out_clip("characters/gdquest_mannequiny/mannequiny-0.3.0.glb", "dash"));
  CHECK_FALSE(is_held_out_clip("characters/quaternius_rpg_monk/Monk.gltf", "idle")); // exact
  REQUIRE_SHARED_DATA();
  PoolOptions o;
  o.generated_targets = 0;
  o.generated_sources = 0;
  o.shared_dir = shared_data();
  o.cmu_train = false; // 72 MB of BVH: not needed to check the glTF clips
  TrainPool pool = build_train_pool(o);
  int clips = 0;
  for (const TrainSource& s : pool.sources) {
    INFO(s.label);
    CHECK(s.character.source_path.find("motions/cmu/") == std::string::npos);
    for (const Motion& m : s.motions) {
      for (const HeldOutClip& h : held_out_shared_clips())
        if (s.character.source_path.find(h.file) != std::string::npos) {
          CHECK(std::string(h.clip) != "*");
          CHECK(m.name != h.clip);
        }
      ++clips;
    }
  }
  CHECK(clips >= 20); // the shared clips left for training
}
