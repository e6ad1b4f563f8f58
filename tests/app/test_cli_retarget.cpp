// tactile retarget and tactile eval on shared files: outputs, report keys, refused settings and
// outputs (clear message, non-zero exit, no file left).
#include "engine/core/files.h"
#include "tests/io/test_gltf_reference.h"
#include "tests/support.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <functional>

using namespace tactile::test;
namespace fs = std::filesystem;

namespace {

std::string mannequin() {
  return data_path("characters/gdquest_mannequiny/mannequiny-0.3.0.glb");
}
std::string cesium() {
  return data_path("characters/cesium_man/CesiumMan.glb");
}

std::string retarget_args(const std::string& method, const std::string& out) {
  return "retarget --quiet --source '" + mannequin() + "' --clip run --target '" + cesium() +
         "' --method " + method + " --out '" + out + "'";
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream f(path);
  REQUIRE(f.good());
  return nlohmann::json::parse(f);
}

// The bundled clap retargeted with `method` onto `target` (an edited bulky): the exit code,
// with the output in `log`.
int retarget_clap_onto(const std::string& target, const std::string& method, const std::string& out,
                       std::string& log) {
  return run_command(tactile_cmd("retarget --quiet --source '" +
                                 source_path("assets/motions/clap.glb") + "' --target '" + target +
                                 "' --method " + method + " --out '" + out + "'"),
                     &log);
}

// The bundled bulky with `edit` applied to its glTF JSON, written as dir/name.
std::string edited_bulky(const TempDir& dir, const std::string& name,
                         const std::function<void(json&)>& edit) {
  RefGltf g(source_path("assets/characters/bulky.glb"));
  edit(g.doc);
  const std::string path = dir.file(name);
  write_bytes(path, make_glb(g.doc, g.buffers.at(0)));
  return path;
}

} // namespace

TEST_CASE("retarget writes the target motion and a report with the metric keys", "[app]") {
  REQUIRE_SHARED_DATA();
  TempDir dir;
  const std::string out = dir.file("run.glb"), report = dir.file("run.json");
  std::string log;
  const int rc = run_command(
      tactile_cmd(retarget_args("copy-ik", out) + " --report '" + report + "' --beta 2.5"), &log);
  INFO(log);
  REQUIRE(rc == 0);
  REQUIRE(fs::exists(out));
  const auto j = read_json(report);
  CHECK(j["settings"]["method"] == "copy-ik");
  CHECK(j["settings"]["beta"].get<double>() == Approx(2.5));
  CHECK(j["settings"]["root_pull"].get<double>() == 1.0); // the root pulled to the copy's path
  CHECK(j["settings"]["root_weight"].get<double>() == 1000.0);
  CHECK(j["settings"]["root_step_used"].get<double>() == Approx(0.03)); // copy-ik: not optimize
  CHECK(j["settings"]["redetect_used"].get<int>() == 10);
  for (const char* k :
       {"penetration", "contact_error", "foot_accuracy", "position_error", "penetration_rate"})
    CHECK(j["metrics"].contains(k));
  const int frames = j["frames"].get<int>();
  CHECK(frames > 10);
  CHECK(j["per_frame"].size() == size_t(frames));
  CHECK(j["metrics"]["per_frame"]["penetration"].size() == size_t(frames));

  // The written file re-imports with the clip on the target's skeleton.
  std::string info;
  REQUIRE(run_command(tactile_cmd("info --json '" + out + "' 2>/dev/null"), &info) == 0);
  const auto i = nlohmann::json::parse(info);
  REQUIRE(i["clips"].size() == 1);
  CHECK(i["clips"][0]["frames"].get<int>() == frames);
}

TEST_CASE("retarget --fps resamples the written clip; the report says both rates", "[app]") {
  REQUIRE_SHARED_DATA();
  TempDir dir;
  const std::string out = dir.file("run15.glb"), report = dir.file("run15.json");
  std::string log;
  REQUIRE(
      run_command(tactile_cmd(retarget_args("copy", out) + " --fps 15 --report '" + report + "'"),
                  &log) == 0);
  const auto j = read_json(report);
  const int solved = j["solved_frames"].get<int>();
  const double solved_fps = j["solved_fps"].get<double>();
  REQUIRE(solved_fps > 15);
  CHECK(j["per_frame"].size() == size_t(solved));
  CHECK(j["fps"].get<double>() == 15.0);
  const int frames = j["frames"].get<int>();
  CHECK(std::abs(frames - 1 - (solved - 1) * 15.0 / solved_fps) < 1.0);
  std::string info;
  REQUIRE(run_command(tactile_cmd("info --json '" + out + "' 2>/dev/null"), &info) == 0);
  const auto i = nlohmann::json::parse(info);
  CHECK(i["clips"][0]["frames"].get<int>() == frames);
  CHECK(i["clips"][0]["fps"].get<double>() == 15.0);
}

TEST_CASE("retarget and contacts take --bvh-scale where the units warning says", "[app]") {
  // The bundled clap.bvh (centimetres, found automatically) read at 0.02 m per unit instead:
  // the warning says the scale was given.
  TempDir dir;
  auto run = [&](const std::string& extra, std::string& log) {
    return run_command(tactile_cmd("retarget --quiet --source '" +
                                   source_path("assets/motions/clap.bvh") + "' --target '" +
                                   source_path("assets/characters/bulky.glb") +
                                   "' --method copy --out '" + dir.file("c.glb") + "'" + extra),
                       &log);
  };
  std::string automatic, given, bad;
  REQUIRE(run("", automatic) == 0);
  CHECK(automatic.find("--bvh-scale M overrides") != std::string::npos);
  REQUIRE(run(" --bvh-scale 0.02", given) == 0);
  CHECK(given.find("0.02 m per file unit (given)") != std::string::npos);
  CHECK(run(" --bvh-scale -1", bad) != 0);
  CHECK(bad.find("--bvh-scale") != std::string::npos);
  std::string contacts;
  CHECK(run_command(tactile_cmd("contacts --brief --quiet --source '" +
                                source_path("assets/motions/clap.bvh") + "' --bvh-scale 0.02"),
                    &contacts) == 0);
  CHECK(contacts.find("(given)") != std::string::npos);
}

TEST_CASE("retarget with optimize writes a BVH", "[app]") {
  REQUIRE_SHARED_DATA();
  TempDir dir;
  const std::string out = dir.file("run.bvh");
  std::string log;
  const int rc = run_command(tactile_cmd(retarget_args("optimize", out) +
                                         " --iters 3 --redetect 2 --root-weight 50 --report '" +
                                         dir.file("run.json") + "'"),
                             &log);
  INFO(log);
  REQUIRE(rc == 0);
  CHECK(log.find("optimize") != std::string::npos);
  const auto j = read_json(dir.file("run.json"));
  CHECK(j["settings"]["redetect_used"].get<int>() == 2);
  CHECK(j["settings"]["root_weight"].get<double>() == 50.0);
  std::string info;
  REQUIRE(run_command(tactile_cmd("info --json '" + out + "' 2>/dev/null"), &info) == 0);
  CHECK(nlohmann::json::parse(info)["clips"][0]["frames"].get<int>() > 10);
}

TEST_CASE("retarget refuses bad settings and outputs without leaving a file", "[app]") {
  REQUIRE_SHARED_DATA();
  TempDir dir;
  const std::string out = dir.file("x.glb");
  struct Bad {
    std::string extra, says;
  };
  for (const Bad& b :
       {Bad{"--beta -1", "beta"}, Bad{"--iters 0", "iterations"}, Bad{"--sigma nan", "sigma"},
        Bad{"--geodesic maybe", "geodesic"}, Bad{"--root-step -0.1", "root step"},
        Bad{"--root-pull 2", "root pull"}, Bad{"--redetect -3", "redetect"},
        Bad{"--root-weight -1", "root weight"}, Bad{"--fps 1e9", "fps must be at most 1000"},
        Bad{"--iters 2000000000", "at most 10000"},
        Bad{"--step 1e30", "step must be at most 10"}}) {
    std::string log;
    const int rc = run_command(tactile_cmd(retarget_args("optimize", out) + " " + b.extra), &log);
    INFO(b.extra << ": " << log);
    CHECK(rc != 0);
    CHECK(log.find(b.says) != std::string::npos);
    CHECK_FALSE(fs::exists(out));
  }
  std::string log;
  CHECK(run_command(tactile_cmd(retarget_args("teleport", out)), &log) != 0);
  CHECK(log.find("copy-ik") != std::string::npos); // lists the known methods
  CHECK(run_command(tactile_cmd(retarget_args("copy", dir.file("x.obj"))), &log) == 2);
  const std::string unwritable = dir.file("no/such/dir/x.glb");
  CHECK(run_command(tactile_cmd(retarget_args("copy", unwritable)), &log) == 1);
  CHECK(log.find("no/such/dir") != std::string::npos);
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("eval prints the methods x metrics table over cases relative to the file", "[app]") {
  REQUIRE_SHARED_DATA();
  TempDir dir;
  fs::create_symlink(mannequin(), dir.file("source.glb"));
  fs::create_symlink(cesium(), dir.file("cesium.glb"));
  {
    std::ofstream f(dir.file("cases.json"));
    f << R"([{"name": "run", "source": "source.glb", "clip": "run", "target": "cesium.glb"},
             {"name": "idle", "source": "source.glb", "clip": "idle", "target": "cesium.glb"}])";
  }
  const std::string md = dir.file("t.md"), js = dir.file("t.json");
  std::string log;
  const int rc = run_command(tactile_cmd("eval --quiet --cases '" + dir.file("cases.json") +
                                         "' --methods copy,copy-ik --markdown '" + md +
                                         "' --json '" + js + "'"),
                             &log);
  INFO(log);
  REQUIRE(rc == 0);
  CHECK(log.find("| copy-ik") != std::string::npos);
  std::ifstream m(md);
  std::string table((std::istreambuf_iterator<char>(m)), {});
  CHECK(table.find("| method | penetration | contact_error") != std::string::npos);
  CHECK(table.find("| idle | copy-ik") != std::string::npos);
  const auto j = read_json(js);
  CHECK(j.dump().find("position_error") != std::string::npos);
}

TEST_CASE("eval refuses a malformed cases file naming it", "[app]") {
  TempDir dir;
  std::string log;
  {
    std::ofstream f(dir.file("bad.json"));
    f << "[{\"name\": \"x\", \"source\": ";
  }
  CHECK(run_command(tactile_cmd("eval --quiet --cases '" + dir.file("bad.json") + "'"), &log) == 1);
  CHECK(log.find("bad.json") != std::string::npos);
  {
    std::ofstream f(dir.file("nosrc.json"));
    f << R"([{"name": "x", "target": "t.glb", "clip": "run"}])";
  }
  CHECK(run_command(tactile_cmd("eval --quiet --cases '" + dir.file("nosrc.json") + "'"), &log) ==
        1);
  CHECK(log.find("source") != std::string::npos);
  CHECK(run_command(tactile_cmd("eval --quiet --cases '" + dir.file("missing.json") + "'"), &log) ==
        1);
  CHECK(log.find("missing.json") != std::string::npos);
  // A misspelt key would have measured against copy; two rows of one name could not be told
  // apart: both refused before any work.
  const std::string a = R"({"name": "a", "source": "s.glb", "target": "t.glb")";
  for (const auto& [body, problem] :
       {std::pair<std::string, std::string>{"[" + a + R"(, "refrence": "gt.bvh"}])",
                                            "unknown key \"refrence\""},
        {"[" + a + "}, " + a + "}]", "repeats the name \"a\""},
        {"[" + a + R"(, "clip": [1]}])", "\"clip\" must be a string"}}) {
    std::ofstream(dir.file("keys.json")) << body;
    CHECK(run_command(tactile_cmd("eval --quiet --cases '" + dir.file("keys.json") + "'"), &log) ==
          1);
    INFO(log);
    CHECK(log.find(problem) != std::string::npos);
  }
}

TEST_CASE("eval and retarget measure the position error against a case's reference", "[app]") {
  const fs::path assets = source_path("assets");
  TempDir dir;
  {
    std::ofstream f(dir.file("cases.json"));
    f << "[{\"name\": \"clap\", \"source\": \"" << (assets / "motions/clap.glb").string()
      << "\", \"target\": \"" << (assets / "characters/slim.glb").string()
      << "\", \"reference\": \"" << (assets / "references/slim/clap.bvh").string() << "\"}]";
  }
  const std::string js = dir.file("t.json");
  std::string log;
  int rc = run_command(tactile_cmd("eval --quiet --cases '" + dir.file("cases.json") +
                                   "' --methods copy --json '" + js + "'"),
                       &log);
  INFO(log);
  REQUIRE(rc == 0);
  const auto j = read_json(js);
  const auto& copy = j["cases"][0]["methods"]["copy"];
  CHECK(copy["position_reference"] == "reference");
  // The copy is not the motion authored on slim: a non-zero error, under 10 cm RMS.
  CHECK(copy["position_error"].get<double>() > 1e-7);
  CHECK(copy["position_error"].get<double>() < 0.01);

  // `--methods reference` scores the ground truth itself: no position error against itself,
  // the figures `tactile metrics` gives the same file; nothing for a case without one.
  {
    std::ofstream f(dir.file("two.json"));
    f << "[{\"name\": \"clap\", \"source\": \"" << (assets / "motions/clap.glb").string()
      << "\", \"target\": \"" << (assets / "characters/slim.glb").string()
      << "\", \"reference\": \"" << (assets / "references/slim/clap.bvh").string()
      << "\"}, {\"name\": \"no gt\", \"source\": \"" << (assets / "motions/clap.glb").string()
      << "\", \"target\": \"" << (assets / "characters/child.glb").string() << "\"}]";
  }
  rc = run_command(tactile_cmd("eval --quiet --cases '" + dir.file("two.json") +
                               "' --methods reference,copy --json '" + js + "'"),
                   &log);
  REQUIRE(rc == 0);
  CHECK(log.find("| reference") != std::string::npos);
  const auto r = read_json(js);
  const auto& gt = r["cases"][0]["methods"]["reference"];
  CHECK(gt["position_error"].get<double>() == 0.0);
  CHECK(gt["penetration"].get<double>() <
        r["cases"][0]["methods"]["copy"]["penetration"].get<double>());
  CHECK(r["cases"][1]["methods"]["reference"]["penetration"].is_null());
  CHECK(log.find("| reference (1 of 2 cases)") != std::string::npos); // its mean covers one
  CHECK(r["mean"]["reference"]["cases_scored"].get<int>() == 1);
  CHECK(r["mean"]["copy"]["cases_scored"].get<int>() == 2);
  CHECK(r["mean"]["reference"]["penetration"].get<double>() ==
        Approx(gt["penetration"].get<double>()));
  const std::string mj = dir.file("m.json");
  REQUIRE(
      run_command(
          tactile_cmd("metrics --quiet --source '" + (assets / "motions/clap.glb").string() +
                      "' --target '" + (assets / "characters/slim.glb").string() + "' --result '" +
                      (assets / "references/slim/clap.bvh").string() + "' --json '" + mj + "'"),
          &log) == 0);
  const auto m = read_json(mj);
  CHECK(gt["penetration"].get<double>() == Approx(m["penetration"].get<double>()).epsilon(1e-6));
  CHECK(gt["contact_error"].get<double>() ==
        Approx(m["contact_error"].get<double>()).epsilon(1e-6));

  // A reference that holds no motion is refused, naming the file; no output is left.
  const std::string out = dir.file("x.bvh");
  const std::string bad = (assets / "characters/slim.glb").string();
  rc = run_command(tactile_cmd("retarget --quiet --source '" +
                               (assets / "motions/clap.glb").string() + "' --target '" + bad +
                               "' --method copy --out '" + out + "' --reference '" + bad + "'"),
                   &log);
  CHECK(rc == 1);
  CHECK(log.find("slim.glb") != std::string::npos);
  CHECK(log.find("holds no motion") != std::string::npos);
  CHECK(!fs::exists(out));
}

TEST_CASE("retarget prints the loader's warnings before an error that needs what it skipped",
          "[app]") {
  // The bundled bulky with its skin weights stripped: the loader skips the mesh (a warning) and
  // network+eso, which needs one, fails; the warning says why, before the error.
  TempDir dir;
  const std::string target = edited_bulky(dir, "unweighted.glb", [](json& doc) {
    for (auto& mesh : doc["meshes"])
      for (auto& prim : mesh["primitives"])
        prim["attributes"].erase("WEIGHTS_0");
  });
  const std::string out = dir.file("x.glb");
  std::string log;
  const int rc = retarget_clap_onto(target, "network+eso", out, log);
  INFO(log);
  CHECK(rc == 1);
  const size_t warned = log.find("warning: " + target + ": mesh 0");
  const size_t failed = log.find("need a target mesh");
  CHECK(log.find("no JOINTS_0/WEIGHTS_0; skipped") != std::string::npos);
  REQUIRE(warned != std::string::npos);
  REQUIRE(failed != std::string::npos);
  CHECK(warned < failed);
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("retarget onto a skeleton that is no humanoid names the file", "[app]") {
  // The bundled bulky with its 22 joints renamed and rechained into one line (a snake): no map.
  TempDir dir;
  const std::string target = edited_bulky(dir, "snake.glb", [](json& doc) {
    const json joints = doc["skins"][0]["joints"];
    for (size_t i = 0; i < joints.size(); ++i) {
      json& node = doc["nodes"][joints[i].get<int>()];
      node.erase("children");
      node["name"] = "segment" + std::to_string(i);
      if (i + 1 < joints.size()) node["children"] = json::array({joints[i + 1]});
    }
  });
  const std::string out = dir.file("x.glb");
  std::string log;
  const int rc = retarget_clap_onto(target, "copy", out, log);
  INFO(log);
  CHECK(rc == 1);
  CHECK(log.find("error: " + target + ": not a usable humanoid skeleton") != std::string::npos);
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("retarget, make-motion, eval and render take humanoid map overrides", "[app]") {
  TempDir dir;
  auto write_map = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir.file(name)) << text;
    return dir.file(name);
  };
  const std::string no_head = write_map("no_head.json", R"({"Head": null})");
  // The source's left arm chain mapped one joint up: the copy turns other joints.
  const std::string shifted =
      write_map("shifted.json", R"({"LeftShoulder": null, "LeftArm": "LeftShoulder",
                                    "LeftForeArm": "LeftArm", "LeftHand": "LeftForeArm"})");
  const std::string no_chest = write_map("no_chest.json", R"({"Spine2": null})");
  const std::string bulky = source_path("assets/characters/bulky.glb");
  const std::string clap = source_path("assets/motions/clap.glb");
  auto retarget = [&](const std::string& maps, const std::string& out, std::string& log) {
    return run_command(tactile_cmd("retarget --quiet --source '" + clap + "' --target '" + bulky +
                                   "' --method copy --out '" + out + "' " + maps),
                       &log);
  };
  std::string log;
  // An override that leaves the target without a head: refused, naming the override.
  const std::string refused = dir.file("refused.glb");
  CHECK(retarget("--target-map '" + no_head + "'", refused, log) == 1);
  CHECK(log.find("missing Head") != std::string::npos);
  CHECK(log.find("after the override " + no_head) != std::string::npos);
  CHECK(retarget("--map '" + no_head + "'", refused, log) == 1); // the source's
  CHECK(log.find("after the override " + no_head) != std::string::npos);
  CHECK_FALSE(fs::exists(refused));
  // Usable overrides are used: the outputs differ from the automatic map's.
  const std::string plain = dir.file("plain.glb"), moved = dir.file("moved.glb");
  REQUIRE(retarget("", plain, log) == 0);
  REQUIRE(retarget("--map '" + shifted + "'", moved, log) == 0);
  CHECK(tactile::read_file_bytes(plain) != tactile::read_file_bytes(moved));
  // make-motion's character, an eval case's keys, render's count check.
  CHECK(run_command(tactile_cmd("make-motion --quiet --character '" + bulky + "' --map '" +
                                no_head + "' --motion clap --out '" + dir.file("m.glb") + "'"),
                    &log) == 1);
  CHECK(log.find("after the override " + no_head) != std::string::npos);
  std::ofstream(dir.file("cases.json")) << R"([{"source": ")" << clap << R"(", "target": ")"
                                        << bulky << R"(", "target_map": "no_head.json"}])";
  CHECK(run_command(
            tactile_cmd("eval --quiet --methods copy --cases '" + dir.file("cases.json") + "'"),
            &log) == 1);
  CHECK(log.find("after the override " + no_head) != std::string::npos);
  CHECK(log.find("case \"case 0\" of " + dir.file("cases.json") + ": ") != std::string::npos);
  std::ofstream(dir.file("absent.json")) << R"([{"source": ")" << clap << R"(", "target": ")"
                                         << bulky << R"(", "map": "nowhere.json"}])";
  CHECK(run_command(
            tactile_cmd("eval --quiet --methods copy --cases '" + dir.file("absent.json") + "'"),
            &log) == 1);
  CHECK(log.find("case 0: \"map\" file not found: " + dir.file("nowhere.json")) !=
        std::string::npos);
  CHECK(run_command(tactile_cmd("render --quiet --source '" + clap + "' --target '" + bulky +
                                "' --target '" + bulky + "' --target-map '" + no_chest +
                                "' --target-map '" + no_chest + "' --target-map '" + no_chest +
                                "' --out '" + dir.file("r.mp4") + "'"),
                    &log) == 2);
  CHECK(log.find("--target-map is given 3 times for 2 targets") != std::string::npos);
}
