// tactile render: the source motion and its retargets onto one or more targets (several methods
// side by side) rendered offscreen (OSMesa, no display needed) to an H.264 .mp4 or PNG frames.
#include "app/cli.h"
#include "app/render_tracks.h"
#include "app/settings_flags.h"
#include "engine/core/error.h"
#include "engine/io/io.h"
#include "engine/render/render_job.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace tactile::cli {
namespace {

namespace fs = std::filesystem;

std::string stem_of(const std::string& path) {
  return fs::path(path).stem().string();
}

// The bundled defaults (assets/README.md): the average character doing hands-on-hips onto
// bulky and slim; else two characters of the shared data.
void default_inputs(std::string& source, std::string& clip, std::vector<std::string>& targets) {
  std::error_code ec;
  const fs::path assets = fs::path(TACTILE_SOURCE_DIR) / "assets";
  if (source.empty() && fs::exists(assets / "motions/hands-on-hips.glb", ec))
    source = (assets / "motions/hands-on-hips.glb").string();
  if (!source.empty() && targets.empty())
    for (const char* t : {"bulky", "slim"})
      if (fs::exists(assets / "characters" / (std::string(t) + ".glb"), ec))
        targets.push_back((assets / "characters" / (std::string(t) + ".glb")).string());
  if (!source.empty() && !targets.empty()) return;
  const char* env = std::getenv("TACTILE_DATA");
  const fs::path data = env ? fs::path(env) : fs::path(TACTILE_SHARED_DATA);
  const fs::path s = data / "characters/kaykit_adventurers/Rig_Medium_General.glb";
  const fs::path t = data / "characters/kaykit_adventurers/Barbarian.glb";
  if (source.empty() && fs::exists(s, ec)) {
    source = s.string();
    if (clip.empty()) clip = "Interact";
  }
  if (targets.empty() && fs::exists(t, ec)) targets.push_back(t.string());
  if (source.empty() || targets.empty())
    throw Error("no bundled defaults: no " + (assets / "motions/hands-on-hips.glb").string() +
                " and no characters in " + data.string() +
                " (give --source and --target, or set TACTILE_DATA)");
}

int run(int argc, char** argv) {
  std::string source, motion, clip, out = "render.mp4", camera = "front", layout = "auto";
  std::string overlays = "contacts,penetrations,feet,labels";
  std::vector<std::string> targets, methods;
  int width = 1280, height = 720, frames = 0, samples = 0;
  bool quiet = false, follow = false;
  SettingsFlags sf;
  ArgParser p(
      "render",
      "[--source S] [--motion M | --clip C] [--target T ...] [--methods copy,optimize,...] "
      "[--out OUT.mp4|OUT_DIR/] [--width W --height H --fps F --camera front|side|orbit --follow "
      "--overlays LIST --frames N]",
      "Renders the source motion and its retargets onto each target (one per method) side\n"
      "by side, offscreen (OSMesa: no display needed), to an H.264 .mp4 (ffmpeg, even sizes)\n"
      "or to PNG frames in a folder (frame_00000.png ...). Several targets or methods give a\n"
      "grid of labelled cells with each result's metrics. Method 'rest' shows a target in its\n"
      "rest pose. With no arguments: the bundled defaults (assets/, else shared data).\n"
      "--fps F sets both the video frame rate (default 30) and the retarget's output rate\n"
      "(default the source's).");
  p.option("--source", "S", "source character (.glb/.gltf/.bvh)", &source)
      .option("--motion", "M", "motion file on the source's skeleton (default: a clip of S)",
              &motion)
      .option("--clip", "C", "clip name or index (in M, or in S)", &clip)
      .multi("--target", "T", "target character (repeatable)", &targets, true)
      .multi("--methods", "LIST",
             "comma-separated: rest, copy, copy-ik, optimize, network, ... (default copy)",
             &methods, true)
      .option("--out", "OUT", "OUT.mp4 (H.264) or OUT_DIR/ for PNG frames (default render.mp4)",
              &out)
      .option("--width", "W", "frame width in pixels (default 1280; even for video)", &width)
      .option("--height", "H", "frame height in pixels (default 720; even for video)", &height)
      .option(
          "--camera", "MODE",
          "front | side | orbit (default front: facing the source, whichever way its file faces)",
          &camera)
      .flag("--follow",
            "the camera follows the characters over the floor, framed on one instant instead "
            "of their whole path (clips that travel)",
            &follow)
      .option("--layout", "MODE",
              "auto | row | grid (default auto: one method, up to 4 characters, a row; several "
              "methods or more characters, a grid of cells with their figures, at one scale)",
              &layout)
      .option("--overlays", "LIST",
              "contacts,penetrations,feet,labels,skeleton | all | none (default all but skeleton)",
              &overlays)
      .option("--frames", "N",
              "render N frames (default 0: the clip's length; beyond it the clip loops, as for "
              "an orbit)",
              &frames)
      .option(
          "--samples", "N",
          "MSAA samples, 0 = off (default 0: 4 smooths edges at about 1/3 the speed on llvmpipe)",
          &samples)
      .flag("--quiet", "no progress bar", &quiet);
  sf.declare(p, false);
  MapFlags maps;
  maps.declare(p, true);
  if (!p.parse(argc, argv)) return 0;

  render::RenderSettings rs;
  rs.compose.width = width;
  rs.compose.height = height;
  rs.compose.fps = std::isnan(sf.fps) ? 30.0f : float(sf.fps);
  rs.compose.frames = std::max(0, frames);
  rs.compose.follow = follow;
  rs.samples = std::max(0, samples);
  rs.output.path = out;
  if (frames < 0) throw UsageError("--frames must be positive (or 0: the clip's length)");
  if (!(rs.compose.fps > 0) || rs.compose.fps > 1000)
    throw UsageError("--fps must be within 0..1000 frames per second");
  if (samples < 0 || samples > 16) throw UsageError("--samples must be within 0..16");
  if (camera == "front")
    rs.compose.camera = render::CameraMode::Front;
  else if (camera == "side")
    rs.compose.camera = render::CameraMode::Side;
  else if (camera == "orbit")
    rs.compose.camera = render::CameraMode::Orbit;
  else
    throw UsageError("--camera takes front, side or orbit, got '" + camera + "'");
  if (layout == "auto")
    rs.compose.layout = render::Layout::Auto;
  else if (layout == "row")
    rs.compose.layout = render::Layout::Row;
  else if (layout == "grid")
    rs.compose.layout = render::Layout::Grid;
  else
    throw UsageError("--layout takes auto, row or grid, got '" + layout + "'");
  try {
    rs.compose.overlays = render::OverlayFlags::parse(overlays);
    if (methods.empty()) methods = {"copy"};
    for (const auto& m : methods)
      app::check_render_method(m);
  } catch (const Error& e) {
    throw UsageError(e.what());
  }
  RetargetSettings settings = sf.apply();
  // Refuse a bad output (odd size, missing folder, no ffmpeg) before any long work.
  render::check_output(rs.output, width, height);

  if (source.empty() || targets.empty()) default_inputs(source, clip, targets);
  maps.target(0, targets.size()); // a wrong count is refused before loading
  LoadedInputs in = load_inputs(source, motion, clip, targets.front(), sf.bvh_scale_checked());
  in.source.character.map_override = maps.source;
  in.target.character.map_override = maps.target(0, targets.size());
  std::vector<app::RenderTarget> tg;
  tg.push_back(
      {std::make_shared<Character>(std::move(in.target.character)), stem_of(targets.front())});
  for (size_t i = 1; i < targets.size(); ++i) {
    Character c = load_asset_noting(targets[i], in.warnings, sf.bvh_scale_checked()).character;
    c.map_override = maps.target(i, targets.size());
    tg.push_back({std::make_shared<Character>(std::move(c)), stem_of(targets[i])});
  }
  print_warnings(in.warnings);
  auto src = std::make_shared<Character>(std::move(in.source.character));
  auto mot = std::make_shared<Motion>(std::move(in.motion));
  int max_source_frames = 0;
  if (frames > 0) max_source_frames = int(std::ceil((frames - 1) / rs.compose.fps * mot->fps)) + 2;

  if (methods.size() > 1 && rs.compose.layout == render::Layout::Auto)
    rs.compose.layout = render::Layout::Grid;
  ProgressBar bar("render", quiet);
  app::BuiltTracks built = app::build_tracks(
      src, mot, stem_of(source) + " (source)", tg, methods, settings, max_source_frames,
      [&](double f, const std::string& s) { return bar.update(0.6 * f, s); });
  rs.compose.front_yaw = built.front_yaw; // "front" faces the source, whichever way it faces
  render::RenderSummary sum =
      render::render_to_output(built.tracks, rs, [&](double f, const std::string& s) {
        return bar.update(0.6 + 0.4 * f, s);
      });
  bar.finish();
  print_warnings(built.warnings);
  std::fputs(app::metrics_table(built.results).c_str(), stdout);
  std::printf("%s: %d frames, %dx%d at %g fps (rendered in %.1f s, %s)\n", sum.path.c_str(),
              sum.frames, width, height, double(rs.compose.fps), sum.seconds, sum.gl.c_str());
  return 0;
}

} // namespace

TACTILE_COMMAND("render", "render a retarget (several methods side by side) to .mp4 or PNG frames",
                run);

} // namespace tactile::cli
