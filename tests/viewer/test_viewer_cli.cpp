// `tactile view` end to end under xvfb-run (skipped without xvfb-run, the tactile binary or a GL
// window): a generated character clapping with its legs crossed through each other, copied
// onto itself, screenshot checked for both characters, the UI, the penetration red on the
// target's legs and the clap's contact colour on both characters; refusals; a bad file shown
// as an error in the window; the stored settings.
#include "engine/core/kinematics.h"
#include "engine/generator/body_params.h"
#include "engine/generator/character.h"
#include "engine/generator/motions.h"
#include "engine/humanoid/humanoid.h"
#include "engine/io/io.h"
#include "engine/render/colors.h"
#include "tests/support.h"

#include <nlohmann/json.hpp>
#include <stb_image.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using tactile::test::run_command;
using tactile::test::tactile_binary;

namespace {

std::string quoted(const std::string& s) {
  return "'" + s + "'";
}

// Why the viewer cannot run here, or "" when it can.
std::string cannot_run() {
  if (!fs::exists(tactile_binary())) return "tactile binary not built: " + tactile_binary();
  if (run_command("command -v xvfb-run") != 0) return "xvfb-run not installed";
  return {};
}

// The viewer under xvfb-run with its X authority file and its error log beside `config` (in the
// test's temporary folder): without -f, xvfb-run makes its own temporary folder and, now and
// then, fails to remove it after the command ("problem while cleaning up temporary
// directory", exit 5 instead of the viewer's status).
std::string view_command(const std::string& config, const std::string& args) {
  static int calls = 0;
  const fs::path dir = fs::path(config).parent_path();
  const std::string n = std::to_string(++calls);
  return "TACTILE_VIEWER_CONFIG=" + quoted(config) + " xvfb-run -a -f " +
         quoted((dir / ("Xauthority-" + n)).string()) + " -e " +
         quoted((dir / ("xvfb-" + n + ".log")).string()) + " -s '-screen 0 1280x720x24' " +
         tactile_binary() + " view " + args;
}

struct Image {
  int w = 0, h = 0;
  std::vector<uint8_t> rgb;
  template <class P> int count(int x0, int y0, int x1, int y1, P pred) const {
    int n = 0;
    for (int y = std::max(0, y0); y < std::min(h, y1); ++y)
      for (int x = std::max(0, x0); x < std::min(w, x1); ++x) {
        const uint8_t* p = &rgb[(size_t(y) * w + x) * 3];
        n += pred(int(p[0]), int(p[1]), int(p[2])) ? 1 : 0;
      }
    return n;
  }
};

Image load_png(const std::string& path) {
  Image im;
  int n = 0;
  unsigned char* d = stbi_load(path.c_str(), &im.w, &im.h, &n, 3);
  if (!d) return im;
  im.rgb.assign(d, d + size_t(im.w) * im.h * 3);
  stbi_image_free(d);
  return im;
}

// A clap on a generated character, with both thighs swung 35 degrees inwards so the legs pass
// through each other on every frame (a known penetration), saved as source and as target.
struct Fixture {
  std::string dir, source, target;
  int contact_frame = -1;
  ~Fixture() {
    std::error_code ec;
    if (!dir.empty()) fs::remove_all(dir, ec);
  }
};

const Fixture& fixture(const tactile::test::TempDir& d) {
  static Fixture f;
  static bool made = false;
  if (made) return f;
  made = true;
  using namespace tactile;
  gen::CharacterOptions co;
  co.vertices = 3000;
  Character c = gen::make_character(gen::body_preset("average"), co);
  gen::AuthoredMotion am = gen::make_motion(c, "clap");
  Motion& m = am.motion;
  const HumanoidMap map = map_humanoid(c.skeleton);
  const float angle = 35.0f * 3.14159265f / 180.0f;
  // World rotations about +Z (the character faces +Z, its left is +X): the left thigh turns
  // towards -X, the right one towards +X.
  const std::pair<Canon, float> legs[] = {{Canon::LeftUpLeg, -angle}, {Canon::RightUpLeg, angle}};
  std::vector<Mat4> world;
  for (int fr = 0; fr < m.frames; ++fr) {
    forward_kinematics(c.skeleton, m, fr, world);
    for (const auto& [leg, a] : legs) {
      const int j = map[leg], p = c.skeleton.parents[size_t(j)];
      const Quat parent(Eigen::Matrix3f(world[size_t(p)].block<3, 3>(0, 0)));
      Quat& q = m.rotation(fr, j);
      q = (parent.conjugate() * Quat(Eigen::AngleAxisf(a, Vec3::UnitZ())) * parent * q)
              .normalized();
    }
  }
  std::vector<int> contact_frames;
  for (int fr = 0; fr < int(am.annotation.frames.size()); ++fr)
    if (!am.annotation.frames[size_t(fr)].contacts.empty()) contact_frames.push_back(fr);
  if (!contact_frames.empty()) f.contact_frame = contact_frames[contact_frames.size() / 2];
  // The fixture outlives the test's TempDir: keep it beside it.
  const fs::path dir =
      d.path.parent_path() / ("tactile-viewer-fixture-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  f.dir = dir.string();
  f.source = (dir / "clap_crossed.glb").string();
  f.target = (dir / "average.glb").string();
  save_glb(f.source, c, {m});
  save_glb(f.target, c, {});
  return f;
}

bool yellow(int r, int g, int b) { // contact_color(0) = (255, 200, 20), shaded
  return r > 150 && g > 105 && b < 90 && r - b > 110 && g - b > 70;
}
bool red(int r, int g, int b) { // kPenetrationColor = (228, 26, 28), shaded
  return r > 120 && g < 80 && b < 80 && r - g > 80;
}
bool saturated(int r, int g, int b) {
  return std::max({r, g, b}) - std::min({r, g, b}) > 25;
}

} // namespace

TEST_CASE("tactile view screenshot: both characters, UI, penetration red, contact colours",
          "[viewer]") {
  if (auto why = cannot_run(); !why.empty()) TACTILE_SKIP(why);
  REQUIRE(tactile::render::contact_color(0) == (tactile::render::Rgba{255, 200, 20, 255}));
  tactile::test::TempDir d;
  const Fixture& fx = fixture(d);
  REQUIRE(fx.contact_frame > 0);
  const std::string png = d.file("view.png");
  std::string out;
  int rc =
      run_command(view_command(d.file("viewer.json"),
                               "--source " + quoted(fx.source) + " --target " + quoted(fx.target) +
                                   " --set method=copy --width 1280 --height 720"
                                   " --start-frame " +
                                   std::to_string(fx.contact_frame - 1) +
                                   " --frames 2 --screenshot " + quoted(png)),
                  &out);
  INFO(out);
  if (out.find("cannot open a window") != std::string::npos ||
      out.find("cannot create an OpenGL") != std::string::npos)
    TACTILE_SKIP("no GL window under xvfb-run: " + out);
  REQUIRE(rc == 0);
  if (const char* keep = std::getenv("TACTILE_SCREENS")) // to look at it
    fs::copy_file(png, fs::path(keep) / "view-test-clap.png", fs::copy_options::overwrite_existing);
  Image im = load_png(png);
  REQUIRE(im.w == 1280);
  REQUIRE(im.h == 720);
  // The 3D view lies between the side panels (24% of the width each) above the timeline.
  const int vx0 = 307, vx1 = 1280 - 307, vy1 = 720 - 102, mid = (vx0 + vx1) / 2;
  // Both characters: many saturated (body-coloured) pixels in each half of the view.
  CHECK(im.count(vx0, 0, mid, vy1, saturated) > 3000);
  CHECK(im.count(mid, 0, vx1, vy1, saturated) > 3000);
  // The UI: the left panel is ImGui's light window background with dark text on it.
  auto panel_bg = [](int r, int g, int b) {
    return std::abs(r - 240) + std::abs(g - 240) + std::abs(b - 240) < 12;
  };
  auto text = [](int r, int g, int b) { return r + g + b < 200; };
  CHECK(im.count(0, 0, 290, 720, panel_bg) > 290 * 720 / 3);
  CHECK(im.count(0, 0, 290, 720, text) > 800);
  CHECK(im.count(vx1 + 10, 0, 1280, 400, text) > 300); // the metrics panel
  // Penetration red on the target's crossed legs (lower half), none on the source.
  const int red_target = im.count(mid, vy1 / 2, vx1, vy1, red);
  const int red_source = im.count(vx0, 0, mid, vy1, red);
  CHECK(red_target > 150);
  CHECK(red_source < 20);
  // The clap's contact colour on both characters (hands, and the pair lines between them).
  CHECK(im.count(vx0, 0, mid, vy1, yellow) > 15);
  CHECK(im.count(mid, 0, vx1, vy1, yellow) > 15);
}

TEST_CASE("tactile view shows a bad file as an error and exits 1 in batch mode", "[viewer]") {
  if (auto why = cannot_run(); !why.empty()) TACTILE_SKIP(why);
  tactile::test::TempDir d;
  const std::string bad = d.file("broken.glb");
  std::ofstream(bad) << "this is not a glb";
  const std::string png = d.file("err.png");
  std::string out;
  int rc = run_command(view_command(d.file("viewer.json"), "--source " + quoted(bad) +
                                                               " --target " + quoted(bad) +
                                                               " --screenshot " + quoted(png)),
                       &out);
  INFO(out);
  if (out.find("cannot open a window") != std::string::npos)
    TACTILE_SKIP("no GL window under xvfb-run: " + out);
  CHECK(rc == 1);
  CHECK(out.find("broken.glb") != std::string::npos);
  Image im = load_png(png);
  REQUIRE(im.w > 0);
  // The error window (light red background) is drawn over the view.
  auto error_bg = [](int r, int g, int b) {
    return r > 245 && g > 225 && g < 245 && b > 225 && b < 245;
  };
  CHECK(im.count(0, 0, im.w, im.h, error_bg) > 2000);
}

TEST_CASE("tactile view refuses bad flags and keeps its settings between runs", "[viewer]") {
  if (auto why = cannot_run(); !why.empty()) TACTILE_SKIP(why);
  tactile::test::TempDir d;
  std::string out;
  CHECK(run_command(tactile_binary() + " view --set lambda=abc --frames 1", &out) == 2);
  CHECK(out.find("lambda") != std::string::npos);
  CHECK(run_command(tactile_binary() + " view --set colour=blue --frames 1", &out) == 2);
  CHECK(run_command(tactile_binary() + " view --frames 1 --screenshot " +
                        quoted(d.file("no/such/dir/x.png")),
                    &out) == 1);
  CHECK(out.find("x.png") != std::string::npos);
  const std::string no_display =
      "env -u DISPLAY TACTILE_VIEWER_CONFIG=" + quoted(d.file("v.json")) + " " + tactile_binary() +
      " view --frames 1";
  CHECK(run_command(no_display, &out) == 1);
  CHECK(out.find("xvfb-run") != std::string::npos);

  // --set values are stored; the next run starts from them.
  const Fixture& fx = fixture(d);
  const std::string cfg = d.file("keep.json");
  const std::string files = "--source " + quoted(fx.source) + " --target " + quoted(fx.target);
  int rc = run_command(
      view_command(
          cfg, files + " --set lambda=3.5 --set method=copy-ik --set root_weight=500 --frames 1"),
      &out);
  INFO(out);
  if (out.find("cannot open a window") != std::string::npos)
    TACTILE_SKIP("no GL window under xvfb-run: " + out);
  REQUIRE(rc == 0);
  std::ifstream in(cfg);
  REQUIRE(in.good());
  nlohmann::json j = nlohmann::json::parse(in);
  CHECK(j["settings"]["lambda"].get<double>() == 3.5);
  CHECK(j["settings"]["method"].get<std::string>() == "copy-ik");
  CHECK(j["settings"]["root_weight"].get<double>() == 500.0);
  CHECK(j["recent"].size() == 2);
  CHECK(j["recent"][0].get<std::string>() == fx.target);

  // Values the user never changed follow changed defaults; values they set are kept. A file
  // of a version without stored defaults gets the current weights.
  const nlohmann::json now = j["settings"]["defaults"];
  REQUIRE(now.is_object());
  nlohmann::json edited = j;
  edited["settings"]["gamma"] = 7.0;             // equal to the (pretend) old default
  edited["settings"]["defaults"]["gamma"] = 7.0; // a default that has changed since
  edited["settings"]["lambda"] = 3.5;            // set by the user (old default: the current)
  {
    std::ofstream f(cfg);
    f << edited.dump();
  }
  rc = run_command(view_command(cfg, files + " --frames 1"), &out);
  REQUIRE(rc == 0);
  // Every stored key is read back (the derived step_used / root_step_used are not settings).
  CHECK(out.find("stored setting skipped") == std::string::npos);
  j = nlohmann::json::parse(std::ifstream(cfg));
  CHECK(j["settings"]["gamma"] == now["gamma"]);
  CHECK(j["settings"]["lambda"].get<double>() == 3.5);
  nlohmann::json old = j;
  old["settings"].erase("defaults");
  old["settings"]["rho"] = 1.0;
  {
    std::ofstream f(cfg);
    f << old.dump();
  }
  rc = run_command(view_command(cfg, files + " --frames 1"), &out);
  REQUIRE(rc == 0);
  CHECK(out.find("older version") != std::string::npos);
  j = nlohmann::json::parse(std::ifstream(cfg));
  CHECK(j["settings"]["rho"] == now["rho"]);
  CHECK(j["settings"]["method"].get<std::string>() == "copy-ik");

  // --defaults (the Defaults button): the shipped weights, the chosen method kept.
  rc = run_command(view_command(cfg, files + " --set lambda=3.5 --set root_weight=500 --frames 1"),
                   &out);
  REQUIRE(rc == 0);
  REQUIRE(nlohmann::json::parse(std::ifstream(cfg))["settings"]["lambda"].get<double>() == 3.5);
  rc = run_command(view_command(cfg, files + " --defaults --frames 1"), &out);
  REQUIRE(rc == 0);
  j = nlohmann::json::parse(std::ifstream(cfg));
  CHECK(j["settings"]["lambda"] == now["lambda"]);
  CHECK(j["settings"]["root_weight"] == now["root_weight"]);
  CHECK(j["settings"]["method"].get<std::string>() == "copy-ik");
}
