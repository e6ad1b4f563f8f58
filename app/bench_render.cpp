// `tactile bench render`: offscreen frames per second at 1280x720 with two 20k-vertex skinned
// characters (procedural stand-in figures walking, all overlays on), split into the CPU compose
// step (FK, skinning matrices, overlay painting), the GL draw (OSMesa llvmpipe, to glFinish) and
// the read-back, with and without 4x MSAA; plus the whole pipeline into an H.264 .mp4.
#include "app/bench.h"
#include "engine/core/error.h"
#include "engine/render/offscreen.h"
#include "engine/render/render_job.h"
#include "engine/render/renderer.h"
#include "engine/render/stand_in.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

namespace {

using namespace tactile;
using namespace tactile::render;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

std::vector<Track> bench_tracks(int vertices) {
  std::vector<Track> tracks;
  for (int i = 0; i < 2; ++i) {
    auto c = std::make_shared<Character>(make_test_figure(i ? 1.6f : 1.8f, vertices));
    auto m = std::make_shared<Motion>(make_test_motion(c->skeleton, 60, 30));
    Track t;
    t.character = c;
    t.motion = m;
    t.label = i ? "target" : "source";
    t.notes = {"pen 0.0000  contact err 0.0000"};
    // Overlays on every frame: a contact patch, a foot, some flagged triangles.
    std::vector<int> left_foot;
    for (int v = 0; v < c->mesh.vertex_count(); ++v)
      if (c->mesh.positions[size_t(v)].y() < 0.08f && c->mesh.positions[size_t(v)].x() > 0)
        left_foot.push_back(v);
    t.foot_vertices = {left_foot, {}};
    t.overlays.resize(60);
    for (int f = 0; f < 60; ++f) {
      t.overlays[size_t(f)].contacts = {{0, 100, c->mesh.vertex_count() / 2}};
      t.overlays[size_t(f)].foot_contact = {f % 30 < 15, false};
      for (int k = 0; k < 200; ++k)
        t.overlays[size_t(f)].penetrating_triangles.push_back(k * 7);
    }
    tracks.push_back(t);
  }
  return tracks;
}

struct Split {
  double compose = 0, draw = 0, read = 0, total = 0;
  double cpu = 0; ///< process CPU time per frame (all threads), mean
};

Split measure(const std::vector<Track>& tracks, int w, int h, int samples, int frames) {
  ComposeOptions co;
  co.width = w;
  co.height = h;
  co.overlays = OverlayFlags::parse("all");
  Composer comp(tracks, co);
  OffscreenContext ctx(w, h, samples);
  Renderer r(OffscreenContext::get_proc());
  std::vector<int> ids;
  for (const auto& t : comp.tracks())
    ids.push_back(r.upload(*t.character));
  comp.set_mesh_ids(ids);
  std::vector<uint8_t> rgba;
  std::vector<double> c, d, rd, tot;
  double cpu0 = 0;
  for (int i = -2; i < frames; ++i) { // two warm-up frames (shader variants compile)
    if (i == 0) cpu0 = bench::process_cpu_ms();
    auto t0 = Clock::now();
    Scene s = comp.frame(std::max(i, 0) % comp.frame_count());
    double tc = ms_since(t0);
    auto t1 = Clock::now();
    ctx.bind();
    r.render(s, w, h);
    r.gl().Finish();
    double td = ms_since(t1);
    auto t2 = Clock::now();
    ctx.read_rgba(rgba);
    double tr = ms_since(t2);
    if (i < 0) continue;
    c.push_back(tc);
    d.push_back(td);
    rd.push_back(tr);
    tot.push_back(tc + td + tr);
  }
  const double cpu = (bench::process_cpu_ms() - cpu0) / std::max(frames, 1);
  return {bench::median(c), bench::median(d), bench::median(rd), bench::median(tot), cpu};
}

double load_average() {
  std::ifstream f("/proc/loadavg");
  double l = -1;
  f >> l;
  return l;
}

void bench_render(const bench::Options& o, bench::Report& r) {
  const int w = o.quick ? 320 : 1280, h = o.quick ? 180 : 720;
  const int vertices = o.quick ? 3000 : 20000;
  const int frames = std::max(10, o.runs * (o.quick ? 2 : 8));
  auto tracks = bench_tracks(vertices);
  r.note("two stand-in figures of " + std::to_string(tracks[0].character->mesh.vertex_count()) +
         " and " + std::to_string(tracks[1].character->mesh.vertex_count()) + " vertices, " +
         std::to_string(w) + "x" + std::to_string(h) + ", all overlays, " + std::to_string(frames) +
         " frames per measurement");
  r.note("load average at start: " + std::to_string(load_average()) + " on " +
         std::to_string(std::thread::hardware_concurrency()) +
         " hardware threads (other work slows llvmpipe)");
  for (int samples : {0, 4}) {
    Split s = measure(tracks, w, h, samples, frames);
    std::string tag = samples ? "msaa4" : "nomsaa";
    r.add("fps_" + tag, s.total > 0 ? 1000.0 / s.total : 0, "frames/s",
          "compose + draw + read-back, median frame time, " +
              std::string(samples ? "4x MSAA" : "no MSAA"));
    r.add("compose_ms_" + tag, s.compose, "ms", "CPU: FK, skinning matrices, overlays, labels");
    r.add("draw_ms_" + tag, s.draw, "ms", "GL draw to glFinish (llvmpipe)");
    r.add("read_ms_" + tag, s.read, "ms", "MSAA resolve + glReadPixels + row flip");
    r.add("cpu_ms_per_frame_" + tag, s.cpu, "ms",
          "process CPU time per frame, all threads (less sensitive to other load than wall time)");
  }
  OffscreenContext probe(16, 16, 0);
  r.note("GL: " + probe.description());
  // The whole pipeline into an H.264 video (ffmpeg competes with llvmpipe for the cores).
  try {
    std::string out = (std::filesystem::temp_directory_path() /
                       ("tactile-bench-render-" + std::to_string(::getpid()) + ".mp4"))
                          .string();
    RenderSettings rs;
    rs.compose.width = w;
    rs.compose.height = h;
    rs.compose.frames = frames;
    rs.compose.overlays = OverlayFlags::parse("all");
    rs.output.path = out;
    RenderSummary sum = render_to_output(tracks, rs);
    std::error_code ec;
    std::filesystem::remove(out, ec);
    r.add("video_fps_msaa4", sum.frames / sum.seconds, "frames/s",
          "render_to_output into .mp4 (libx264 veryfast), set-up included");
  } catch (const Error& e) {
    r.note(std::string("video pipeline not measured: ") + e.what());
  }
}

} // namespace

TACTILE_BENCH_AREA("render", "offscreen render frames/s (1280x720, two 20k-vertex characters)",
                   bench_render);
