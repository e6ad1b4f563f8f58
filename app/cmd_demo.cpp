// tactile demo: the bundled retarget (the generated `average` source doing hands-on-hips onto
// the generated `bulky` target). With a display it opens the viewer on it, already retargeted
// with the best method available; without one (or when no window can be opened) it renders
// `copy` beside that method to demo.mp4 offscreen and prints the metrics table and the path.
#include "app/cli.h"
#include "engine/core/error.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace tactile::cli {
namespace {

namespace fs = std::filesystem;

const Command& command(const std::string& name) {
  for (const Command& c : registry())
    if (c.name == name) return c;
  throw Error("internal error: no '" + name + "' command in this build");
}

int call(const std::string& name, std::vector<std::string> args) {
  args.insert(args.begin(), name);
  std::vector<char*> argv;
  for (auto& a : args)
    argv.push_back(a.data());
  argv.push_back(nullptr);
  return command(name).run(int(args.size()), argv.data());
}

bool have_display() {
  for (const char* v : {"DISPLAY", "WAYLAND_DISPLAY"})
    if (const char* d = std::getenv(v); d && *d) return true;
  return false;
}

int run_demo(int argc, char** argv) {
  std::string out = "demo.mp4", method, motion = "hands-on-hips", target = "bulky";
  bool offscreen = false;
  int frames = 0;
  ArgParser p("demo", "[--offscreen] [--out demo.mp4] [--method M] [--motion NAME] [--target NAME]",
              "The bundled retarget: the generated `average` character performing a contact\n"
              "motion (assets/motions/) onto a generated target (assets/characters/). With a\n"
              "display: the viewer, already retargeted. Without one (or with --offscreen):\n"
              "copy beside the method rendered to --out, then the metrics table and the path.\n"
              "The method defaults to network+eso, the paper's method (the lowest contact and\n"
              "position error in the README's evaluation; optimize penetrates least: --method).");
  p.option("--out", "OUT.mp4", "offscreen video (default demo.mp4 in the current folder)", &out)
      .option("--method", "M", "the method shown beside copy", &method)
      .option("--motion", "NAME", "bundled motion (default hands-on-hips)", &motion)
      .option("--target", "NAME", "bundled target: slim, bulky or child (default bulky)", &target)
      .option("--frames", "N", "offscreen: only the first N frames (default: the whole clip)",
              &frames)
      .flag("--offscreen", "render the video even when a display is present", &offscreen);
  if (!p.parse(argc, argv)) return 0;
  if (frames < 0) throw UsageError("--frames must be positive");

  const fs::path assets = fs::path(TACTILE_SOURCE_DIR) / "assets";
  const fs::path source = assets / "motions" / (motion + ".glb");
  const fs::path tgt = assets / "characters" / (target + ".glb");
  for (const fs::path& f : {source, tgt})
    if (!fs::exists(f))
      throw Error(f.string(), "bundled asset missing (regenerate with ./tactile.sh assets)");
  if (method.empty()) method = "network+eso";

  if (have_display() && !offscreen) {
    std::fprintf(stderr, "tactile demo: opening the viewer on %s -> %s (%s)\n",
                 source.filename().c_str(), tgt.filename().c_str(), method.c_str());
    try {
      return call("view", {"--source", source.string(), "--target", tgt.string(), "--set",
                           "method=" + method});
    } catch (const Error& e) {
      std::fprintf(stderr, "tactile demo: the viewer could not start (%s); rendering instead\n",
                   e.what());
    }
  }
  std::fprintf(stderr, "tactile demo: rendering %s -> %s, copy beside %s, to %s\n",
               source.filename().c_str(), tgt.filename().c_str(), method.c_str(), out.c_str());
  std::vector<std::string> args = {"--source",  source.string(),  "--target", tgt.string(),
                                   "--methods", "copy," + method, "--out",    out};
  if (frames > 0) args.insert(args.end(), {"--frames", std::to_string(frames)});
  const int rc = call("render", args);
  if (rc == 0) std::printf("demo video: %s\n", fs::absolute(out).c_str());
  return rc;
}

} // namespace

TACTILE_COMMAND("demo", "the bundled retarget: the viewer with a display, else demo.mp4", run_demo);

} // namespace tactile::cli
