// `tactile bench view`: the interactive viewer's frame rate at 1280x720 (needs a display: run
// under `xvfb-run -a -s "-screen 0 1280x720x24"`; Mesa llvmpipe there) with two 20k-vertex
// stand-in characters (source walking, target retargeted), every overlay on and the UI drawn,
// vsync off; then the frame time while a retarget (optimize) runs on the viewer's worker thread.
#include "app/bench.h"
#include "app/viewer/viewer_app.h"
#include "engine/core/error.h"
#include "engine/render/stand_in.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <thread>

namespace {

using namespace tactile;

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5))];
}

void bench_view(const bench::Options& o, bench::Report& r) {
  const int w = o.quick ? 640 : 1280, h = o.quick ? 360 : 720;
  const int vertices = o.quick ? 3000 : 20000;
  if (!std::getenv("DISPLAY")) {
    throw Error("bench view: no display (DISPLAY unset), nothing measured: run `xvfb-run -a -s "
                "\"-screen 0 1280x720x24\" tactile bench view`");
  }
  auto source = std::make_shared<Character>(render::make_test_figure(1.8f, vertices));
  source->name = "source";
  auto motion = std::make_shared<Motion>(render::make_test_motion(source->skeleton, 60, 30));
  auto target = std::make_shared<Character>(render::make_test_figure(1.6f, vertices));
  target->name = "target";
  viewer::ViewerOptions vo;
  vo.open.source = "(stand-in source)";
  vo.open.targets = {"(stand-in target)"};
  vo.width = w;
  vo.height = h;
  vo.vsync = false;
  vo.prefs.overlays = render::OverlayFlags::parse("all");
  viewer::ViewerHooks hooks;
  hooks.load = [&](const viewer::OpenRequest& req) {
    viewer::LoadedInputs in;
    in.resolved = req;
    in.source = source;
    in.motion = motion;
    in.source_label = "source";
    in.targets = {target};
    in.target_labels = {"target"};
    return in;
  };
  std::unique_ptr<viewer::ViewerApp> app;
  try {
    app = std::make_unique<viewer::ViewerApp>(vo, hooks);
  } catch (const Error& e) {
    throw Error(std::string("bench view: no viewer window, nothing measured: ") + e.what());
  }
  const auto t0 = std::chrono::steady_clock::now();
  if (!app->wait_ready(600)) {
    throw Error("bench view: the viewer did not finish loading in 600 s; nothing measured");
  }
  r.add("load_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), "s",
        "open: Retargeter set-up (contacts, correspondence) and the first copy retarget");
  auto counts = app->vertex_counts();
  std::string vc;
  for (int c : counts)
    vc += (vc.empty() ? "" : " and ") + std::to_string(c);
  r.note("stand-in figures of " + vc + " vertices, " + std::to_string(w) + "x" + std::to_string(h) +
         " window, all overlays (contacts, penetrations, feet, labels, "
         "skeleton), UI panels drawn, vsync off");
  r.note("GL: " + app->gl_description());
  r.note(std::to_string(std::thread::hardware_concurrency()) +
         " hardware threads; other load on the machine slows llvmpipe (see `uptime`)");

  const int frames = std::max(30, o.runs * (o.quick ? 4 : 12));
  for (int i = 0; i < 3; ++i)
    app->draw_frame(); // warm-up (shader variants)
  std::vector<double> idle;
  const double cpu0 = bench::process_cpu_ms();
  for (int i = 0; i < frames; ++i)
    idle.push_back(app->draw_frame());
  const double cpu = (bench::process_cpu_ms() - cpu0) / frames;
  const double med = bench::median(idle);
  r.add("fps", med > 0 ? 1000.0 / med : 0, "frames/s", "playing, median frame time");
  r.add("frame_ms", med, "ms", "median frame time (events, UI, scene, ImGui, swap)");
  r.add("frame_ms_p10", percentile(idle, 0.1), "ms",
        "10th percentile frame time (less sensitive to other load on the machine)");
  r.add("frame_ms_p90", percentile(idle, 0.9), "ms", "90th percentile frame time");
  r.add("cpu_ms_per_frame", cpu, "ms", "process CPU time per frame, all threads");

  // What the frame time goes to: the same frames without the overlays, then without the UI
  // panels (the 3D view then fills the window: more pixels of scene, none of UI).
  auto median_of = [&](int n) {
    std::vector<double> t;
    for (int i = 0; i < 2; ++i)
      app->draw_frame(); // settle (ImGui lays out over two frames)
    for (int i = 0; i < n; ++i)
      t.push_back(app->draw_frame());
    return bench::median(t);
  };
  const int part = std::max(20, frames / 2);
  app->set_overlays(render::OverlayFlags::parse("none"));
  r.add("frame_ms_no_overlays", median_of(part), "ms",
        "median frame time, overlays off (no contact/penetration/foot colours, lines, labels)");
  app->set_overlays(render::OverlayFlags::parse("all"));
  app->set_panels_hidden(true);
  r.add("frame_ms_no_panels", median_of(part), "ms",
        "median frame time, all overlays, UI panels hidden (Tab): the view fills the window");
  app->set_panels_hidden(false);

  // A retarget on the worker thread while the window keeps drawing.
  RetargetSettings s;
  s.method = Method::Optimize;
  app->start_retarget(s);
  std::vector<double> busy;
  const auto b0 = std::chrono::steady_clock::now();
  while (busy.size() < size_t(frames) &&
         std::chrono::steady_clock::now() - b0 < std::chrono::seconds(o.quick ? 10 : 40)) {
    const bool running = app->busy();
    const double ms = app->draw_frame();
    if (running) busy.push_back(ms);
    if (!running && !busy.empty()) break;
  }
  if (busy.empty()) {
    r.note("the background retarget ended before a frame was drawn");
  } else {
    r.add("busy_frame_ms", bench::median(busy), "ms",
          "median frame time while an optimize retarget runs on the worker thread");
    r.add("busy_frame_ms_p90", percentile(busy, 0.9), "ms", "90th percentile, same frames");
    r.add("busy_fps", 1000.0 / bench::median(busy), "frames/s", "same frames");
    r.note(std::to_string(busy.size()) + " frames measured during the retarget" +
           (app->busy() ? " (then cancelled)" : " (it finished)"));
  }
}

} // namespace

TACTILE_BENCH_AREA("view",
                   "viewer frames/s (1280x720 window, two 20k-vertex characters, all "
                   "overlays; needs a display: xvfb-run)",
                   bench_view);
