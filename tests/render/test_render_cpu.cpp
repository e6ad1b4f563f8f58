// CPU-side render logic: camera, layout, grid, colours, overlays, fonts, pose sampling. No GL.
#include "engine/core/error.h"
#include "engine/core/kinematics.h"
#include "engine/render/camera.h"
#include "engine/render/colors.h"
#include "engine/render/compose.h"
#include "engine/render/font.h"
#include "engine/render/renderer.h"
#include "engine/render/stand_in.h"
#include "tests/render/render_test_support.h"
#include "tests/support.h"

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <set>

using namespace tactile;
using namespace tactile::render;

namespace {
Bounds box(glm::vec3 lo, glm::vec3 hi) {
  Bounds b;
  b.extend(lo);
  b.extend(hi);
  return b;
}
float color_distance(Rgba a, Rgba b) {
  return std::sqrt(
      float((a.r - b.r) * (a.r - b.r) + (a.g - b.g) * (a.g - b.g) + (a.b - b.b) * (a.b - b.b)));
}
} // namespace

TEST_CASE("camera frame() fits every corner tightly", "[render]") {
  for (float yaw : {0.0f, 0.7f, 1.5707963f}) {
    OrbitCamera cam;
    cam.yaw = yaw;
    Bounds b = box({-0.4f, 0.0f, -0.2f}, {0.5f, 1.8f, 0.3f});
    const float aspect = 16.0f / 9.0f;
    cam.frame(b, aspect, 0.08f);
    glm::mat4 vp = cam.view_projection(aspect);
    float max_ndc = 0;
    for (int i = 0; i < 8; ++i) {
      glm::vec3 c(i & 1 ? b.max.x : b.min.x, i & 2 ? b.max.y : b.min.y, i & 4 ? b.max.z : b.min.z);
      glm::vec4 p = vp * glm::vec4(c, 1);
      REQUIRE(p.w > 0);
      float nx = std::abs(p.x / p.w), ny = std::abs(p.y / p.w);
      CHECK(nx <= 0.921f);
      CHECK(ny <= 0.921f);
      max_ndc = std::max(max_ndc, std::max(nx, ny));
    }
    CHECK(max_ndc > 0.85f); // tight: some corner touches the margin
  }
}

TEST_CASE("camera presets, orbit, pan and zoom", "[render]") {
  OrbitCamera cam;
  cam.target = {0, 1, 0};
  cam.distance = 3;
  cam.preset(CameraPreset::Front);
  CHECK(cam.eye().z > 2.5f);
  CHECK(std::abs(cam.eye().x) < 1e-4f);
  cam.preset(CameraPreset::Side);
  CHECK(cam.eye().x > 2.5f);
  cam.orbit(0, 10.0f);
  CHECK(cam.pitch < 1.5f);
  CHECK(cam.eye().y > cam.target.y);
  cam.preset(CameraPreset::Front);
  glm::vec3 before = cam.target;
  cam.pan(100, 0, 720);
  glm::vec3 moved = cam.target - before;
  CHECK(moved.x < 0); // dragging right moves the scene right, i.e. the target left
  CHECK(std::abs(moved.y) < 1e-5f);
  CHECK(std::abs(moved.z) < 1e-5f);
  float d = cam.distance;
  cam.zoom(0.5f);
  CHECK(cam.distance == Approx(d * 0.5f));
  cam.zoom(-1.0f); // ignored
  CHECK(cam.distance == Approx(d * 0.5f));
  glm::vec2 px;
  glm::mat4 vp = cam.view_projection(1.0f);
  REQUIRE(project_to_pixels(vp, cam.target, 200, 100, px));
  CHECK(px.x == Approx(100).margin(0.01));
  CHECK(px.y == Approx(50).margin(0.01));
  CHECK_FALSE(project_to_pixels(vp, cam.eye() + cam.back(), 200, 100, px)); // behind
}

TEST_CASE("front_yaw: the presets and the row face a character facing +X", "[render]") {
  OrbitCamera cam;
  cam.distance = 3;
  cam.front_yaw = 1.5707963f;
  cam.preset(CameraPreset::Front);
  CHECK(cam.eye().x > 2.5f);
  cam.preset(CameraPreset::Side);
  CHECK(cam.eye().z < -2.5f);
  cam.preset(CameraPreset::Back);
  CHECK(cam.eye().x < -2.5f);
  // A row of two seen from +X runs along -Z (the camera's right), not one behind the other.
  auto fig = std::make_shared<Character>(make_test_figure(1.5f, 2000));
  ComposeOptions o;
  o.front_yaw = 1.5707963f;
  Composer comp({test::make_track(fig, nullptr, "a"), test::make_track(fig, nullptr, "b")}, o);
  REQUIRE(comp.layout() == Layout::Row);
  CHECK(comp.cells()[0].camera.yaw == Approx(1.5707963f));
  CHECK(comp.cells()[0].camera.front_yaw == Approx(1.5707963f));
  const glm::vec3 d = comp.offset(1) - comp.offset(0);
  CHECK(d.z < -0.3f);
  CHECK(std::abs(d.x) < 1e-4f);
}

TEST_CASE("grid_shape picks the cell layout with the largest figures", "[render]") {
  CHECK(grid_shape(1, 1280, 720, 0.5f) == std::array<int, 2>{1, 1});
  CHECK(grid_shape(4, 1280, 720, 0.5f) == std::array<int, 2>{4, 1});
  CHECK(grid_shape(9, 1000, 1000, 1.0f) == std::array<int, 2>{3, 3});
  CHECK(grid_shape(6, 1280, 720, 1.6f) == std::array<int, 2>{3, 2});
}

TEST_CASE("row layout: source first, no overlap, on the floor, centred", "[render]") {
  auto box_c = std::make_shared<Character>(test::make_box_character(4));
  auto fig = std::make_shared<Character>(make_test_figure(1.5f, 2000));
  auto walk = std::make_shared<Motion>(make_test_motion(fig->skeleton, 30, 30));
  // A character whose feet are at y = -1 (like male_base_mesh) is lifted onto the floor.
  auto sunk = std::make_shared<Character>(*box_c);
  for (auto& p : sunk->mesh.positions)
    p.y() -= 1.0f;
  std::vector<Track> tracks = {test::make_track(fig, walk, "source"), test::make_track(box_c),
                               test::make_track(sunk)};
  ComposeOptions o;
  Composer comp(tracks, o);
  REQUIRE(comp.layout() == Layout::Row);
  REQUIRE(comp.cells().size() == 1);
  float prev_max = -1e9f, lo = 1e9f, hi = -1e9f;
  for (int i = 0; i < 3; ++i) {
    Bounds b = comp.swept_bounds(i).translated(comp.offset(i));
    CHECK(b.min.x > prev_max);
    prev_max = b.max.x;
    lo = std::min(lo, b.min.x);
    hi = std::max(hi, b.max.x);
  }
  CHECK((lo + hi) * 0.5f == Approx(0).margin(1e-4));
  CHECK(comp.swept_bounds(1).translated(comp.offset(1)).min.y == Approx(0).margin(1e-4));
  CHECK(comp.swept_bounds(2).translated(comp.offset(2)).min.y == Approx(0).margin(1e-4));
  CHECK(comp.frame_count() == 30); // 29 / 30 s at 30 fps, both ends included
  Scene s = comp.frame(0);
  REQUIRE(s.views.size() == 1);
  CHECK(s.views[0].instances.size() == 3);
  CHECK(s.views[0].instances[0].body == body_color(0));
  CHECK(s.views[0].instances[1].body == body_color(1));
  // The label of the source is anchored above its head.
  bool found = false;
  for (const Label& l : s.views[0].labels)
    if (l.text == "source") {
      found = true;
      CHECK(l.anchored);
      CHECK(l.world.y >= comp.swept_bounds(0).max.y - 1e-4f);
    }
  CHECK(found);
  REQUIRE(s.labels.size() == 1);
  CHECK(s.labels[0].text.rfind("frame 1/30", 0) == 0);
}

TEST_CASE("grid layout: one labelled cell per track, tiling the frame", "[render]") {
  auto c = std::make_shared<Character>(test::make_box_character(2));
  std::vector<Track> tracks;
  for (int i = 0; i < 5; ++i) {
    Track t = test::make_track(c, {}, "cell " + std::to_string(i));
    t.notes = {"metric " + std::to_string(i)};
    tracks.push_back(t);
  }
  ComposeOptions o;
  o.width = 640;
  o.height = 360;
  Composer comp(tracks, o);
  REQUIRE(comp.layout() == Layout::Grid);
  REQUIRE(comp.cells().size() == 5);
  long area = 0;
  for (size_t i = 0; i < 5; ++i) {
    const Cell& a = comp.cells()[i];
    CHECK(a.x >= 0);
    CHECK(a.y >= 0);
    CHECK(a.x + a.width <= 640);
    CHECK(a.y + a.height <= 360);
    area += long(a.width) * a.height;
    for (size_t j = i + 1; j < 5; ++j) {
      const Cell& b = comp.cells()[j];
      bool apart = a.x + a.width <= b.x || b.x + b.width <= a.x || a.y + a.height <= b.y ||
                   b.y + b.height <= a.y;
      CHECK(apart);
    }
  }
  CHECK(area <= 640L * 360L);
  Scene s = comp.frame(0);
  REQUIRE(s.views.size() == 5);
  for (int i = 0; i < 5; ++i) {
    REQUIRE(s.views[size_t(i)].labels.size() == 2);
    CHECK(s.views[size_t(i)].labels[0].text == "cell " + std::to_string(i));
    CHECK(s.views[size_t(i)].labels[1].text == "metric " + std::to_string(i));
    CHECK_FALSE(s.views[size_t(i)].labels[0].anchored);
  }
}

TEST_CASE("grid cells narrower than their figure lines wrap them and frame the figure below",
          "[render]") {
  auto c = std::make_shared<Character>(test::make_box_character(2));
  std::vector<Track> tracks;
  for (int i = 0; i < 11; ++i) { // 6 columns of 213 px at 1280 x 720, as 2 targets x 5 methods
    Track t = test::make_track(c, {}, i == 1 ? "male_base_mesh / network+eso" : "cell");
    t.notes = {"pen 0.0202  contact err 0.0827", "foot acc 1.000  pos err 4.27e-15"};
    tracks.push_back(t);
  }
  ComposeOptions o; // 1280 x 720
  Composer narrow(tracks, o);
  REQUIRE(narrow.layout() == Layout::Grid);
  const Font font = Font::load_default();
  const Scene s = narrow.frame(0);
  REQUIRE(s.views.size() == 11);
  REQUIRE(s.views[0].width < 250);
  for (const View& v : s.views) {
    REQUIRE(v.labels.size() == 5); // the title, then each figure on its own line
    CHECK(v.labels[1].text == "pen 0.0202");
    CHECK(v.labels[4].text == "pos err 4.27e-15");
    for (const Label& l : v.labels) {
      CHECK(l.pixel.x + font.text_width(l.text, l.size_px) <= float(v.width) - 4.0f);
      if (&l != &v.labels.front()) CHECK(l.pixel.y > (&l - 1)->pixel.y);
    }
  }
  CHECK(s.views[1].labels[0].size_px < s.views[0].labels[0].size_px); // the long title shrinks
  // The camera leaves room for the five lines: the figure's top projects below the last one.
  const Cell& cell = narrow.cells()[0];
  const View& v = s.views[0];
  glm::vec2 top;
  REQUIRE(project_to_pixels(
      v.view_projection(),
      glm::vec3(cell.bounds.center().x, cell.bounds.max.y, cell.bounds.center().z), float(v.width),
      float(v.height), top));
  CHECK(top.y > v.labels.back().pixel.y + v.labels.back().size_px);
  // Wide cells keep each line whole.
  o.width = 3840;
  o.height = 1440;
  const Scene wide = Composer(tracks, o).frame(0);
  CHECK(wide.views[0].labels.size() == 3);
  CHECK(wide.views[0].labels[1].text == "pen 0.0202  contact err 0.0827");
}

TEST_CASE("display scales: a character in other units is drawn at body size", "[render]") {
  auto near = [](const std::vector<float>& a, const std::vector<float>& b) {
    REQUIRE(a.size() == b.size());
    for (size_t i = 0; i < a.size(); ++i)
      CHECK(a[i] == Approx(b[i]).epsilon(1e-5));
  };
  near(display_scales({1.75f, 1.2f, 2.4f}), {1, 1, 1}); // body sizes keep their proportions
  near(display_scales({1.75f, 180.0f}), {1, 0.01f});    // centimetres
  near(display_scales({1.75f, 1.2f, 1750.0f}), {1, 1, 0.001f});
  near(display_scales({1.75f, 0.018f}), {1, 100});
  near(display_scales({180.0f, 170.0f}), {1, 1});             // all in other units: as they are
  near(display_scales({4.9f, 0.0015f}), {1, 4.9f / 0.0015f}); // x10^4 would be 15 m: the median
  near(display_scales({1.7f, 0.45f}), {1, 1});                // a small creature keeps its size
  near(display_scales({1.7f, 6.0f}), {1, 1});                 // so does a giant
  near(display_scales({}), {});
  CHECK(display_scale_note(1.0f, 1.8f).empty());
  CHECK(display_scale_note(0.01f, 180.0f) == "drawn x0.01, 180 units tall in its file");

  // A box and its copy 100 times larger side by side: both drawn 1.6 m tall.
  auto box = std::make_shared<Character>(test::make_box_character(2));
  auto big = std::make_shared<Character>(scaled_character(*box, 100.0f));
  ComposeOptions o;
  o.layout = Layout::Row;
  Composer comp({test::make_track(box, {}, "box"), test::make_track(big, {}, "big")}, o);
  CHECK(comp.display_scale(0) == 1.0f);
  CHECK(comp.display_scale(1) == Approx(0.01f));
  CHECK(comp.swept_bounds(1).size().y == Approx(1.6f).epsilon(1e-3));
  const Scene s = comp.frame(0);
  REQUIRE(s.views.size() == 1);
  REQUIRE(s.views[0].instances.size() == 2);
  // The drawn vertices: the big box's top corner at 1.6 m over the floor.
  const Mat4& skin = s.views[0].instances[1].skinning[0];
  const Vec3 top = (skin * Vec4(25.0f, 160.0f, 15.0f, 1.0f)).head<3>();
  CHECK(top.y() == Approx(1.6f).epsilon(1e-3));
  std::vector<std::string> texts;
  for (const Label& l : s.views[0].labels)
    texts.push_back(l.text);
  CHECK(std::count(texts.begin(), texts.end(), "drawn x0.01, 160 units tall in its file") == 1);
  CHECK(comp.tracks()[1].notes.empty()); // the note is drawn, not added to the track
}

TEST_CASE("a render shows every frame of the clip", "[render]") {
  // 139 frames at 30 fps are 4.6 s: 138 / 30.0f * 30 is 137.99999 in float, which dropped the
  // last frame; 115 at 30 too. At 60 fps the same clip takes 277 frames.
  auto c = std::make_shared<Character>(test::make_box_character(2));
  for (int frames : {2, 115, 118, 139, 301}) {
    auto m = std::make_shared<Motion>(Motion::rest_pose(c->skeleton, frames, 30));
    ComposeOptions o;
    CHECK(Composer({test::make_track(c, m)}, o).frame_count() == frames);
    o.fps = 60;
    CHECK(Composer({test::make_track(c, m)}, o).frame_count() == 2 * frames - 1);
  }
  auto m24 = std::make_shared<Motion>(Motion::rest_pose(c->skeleton, 76, 24)); // 3.125 s
  ComposeOptions o;
  CHECK(Composer({test::make_track(c, m24)}, o).frame_count() == 94);
}

TEST_CASE("grid cells share one scale: a smaller character is drawn smaller", "[render]") {
  // Each cell framed its own character to fill it, so a 1.3 m child was as tall as a 1.8 m
  // adult beside it and the same body differed between cells with different label blocks.
  auto big = std::make_shared<Character>(test::make_box_character(2));
  auto small = std::make_shared<Character>(scaled_character(*big, 0.5f));
  Track a = test::make_track(big, {}, "big"), b = test::make_track(small, {}, "small"),
        c = test::make_track(big, {}, "big again");
  c.notes = {"pen 0.1  contact err 0.2", "foot acc 1.0  pos err 0"};
  ComposeOptions o;
  o.layout = Layout::Grid;
  Composer comp({a, b, c}, o);
  const Scene s = comp.frame(0);
  REQUIRE(s.views.size() == 3);
  auto drawn_height = [&](int i, float h) {
    const View& v = s.views[size_t(i)];
    const glm::vec3 at = comp.cells()[size_t(i)].bounds.center();
    glm::vec2 top, bottom;
    REQUIRE(project_to_pixels(v.view_projection(), {at.x, h, at.z}, float(v.width), float(v.height),
                              top));
    REQUIRE(project_to_pixels(v.view_projection(), {at.x, 0.0f, at.z}, float(v.width),
                              float(v.height), bottom));
    return bottom.y - top.y;
  };
  const float h0 = drawn_height(0, 1.6f), h1 = drawn_height(1, 0.8f), h2 = drawn_height(2, 1.6f);
  INFO("pixel heights " << h0 << " " << h1 << " " << h2);
  CHECK(h1 / h0 == Approx(0.5f).epsilon(0.05));
  CHECK(h2 == Approx(h0).epsilon(0.01));
}

TEST_CASE("composer refuses bad tracks", "[render]") {
  auto c = std::make_shared<Character>(test::make_box_character(2));
  CHECK_THROWS_AS(Composer({}, ComposeOptions{}), Error);
  auto wrong = std::make_shared<Motion>(Motion::rest_pose(c->skeleton, 5, 30));
  wrong->joints = 3;
  CHECK_THROWS_WITH(Composer({test::make_track(c, wrong)}, ComposeOptions{}),
                    Catch::Contains("joints"));
  auto empty = std::make_shared<Character>();
  empty->name = "empty";
  CHECK_THROWS_WITH(Composer({test::make_track(empty)}, ComposeOptions{}),
                    Catch::Contains("no mesh"));
}

namespace {
// The box character travelling 4 m along +Z over 2 s (60 frames at 30 fps).
std::shared_ptr<Motion> box_travel(const Character& c) {
  auto m = std::make_shared<Motion>(Motion::rest_pose(c.skeleton, 61, 30));
  const int root = c.skeleton.find("Root");
  for (int f = 0; f < m->frames; ++f)
    m->translation(f, root) += Vec3(0, 0, 4.0f * float(f) / 60.0f);
  return m;
}
} // namespace

TEST_CASE("follow: the camera travels with the characters, framed on one instant", "[render]") {
  auto c = std::make_shared<Character>(test::make_box_character(2));
  auto walk = box_travel(*c);
  ComposeOptions o;
  o.camera = CameraMode::Side; // the row runs along Z, the way the boxes travel
  const std::vector<Track> tracks = {test::make_track(c, walk, "source"),
                                     test::make_track(c, walk, "target")};
  Composer fixed(tracks, o);
  o.follow = true;
  Composer follow(tracks, o);
  REQUIRE(follow.layout() == Layout::Row);
  REQUIRE(follow.frame_count() == 61);

  // Fixed: one camera for the whole clip; the two tracks sit a whole path (4 m) apart.
  CHECK(fixed.frame(0).views[0].camera.target == fixed.frame(60).views[0].camera.target);
  const float apart_fixed = std::abs(fixed.offset(1).z - fixed.offset(0).z);
  CHECK(apart_fixed > 4.0f);
  // Following: the tracks are a box and a gap apart, the camera moves 4 m with them and is
  // nearer than the fixed one, which frames the whole path.
  const float apart = std::abs(follow.offset(1).z - follow.offset(0).z);
  INFO("apart " << apart << " m following, " << apart_fixed << " m fixed");
  CHECK(apart < 1.2f);
  const OrbitCamera a = follow.frame(0).views[0].camera, b = follow.frame(60).views[0].camera;
  CHECK(b.target.z - a.target.z == Approx(4.0f).margin(0.01f));
  CHECK(b.target.x == Approx(a.target.x).margin(1e-5f));
  CHECK(b.target.y == Approx(a.target.y).margin(1e-5f));
  CHECK(follow.frame(30).views[0].camera.target.z - a.target.z == Approx(2.0f).margin(0.01f));
  CHECK(a.distance < 0.6f * fixed.frame(0).views[0].camera.distance);
  // Labels ride over the characters' current places.
  for (int f : {0, 60}) {
    const Scene s = follow.frame(f);
    for (const Label& l : s.views[0].labels)
      if (l.text == "source") {
        const float z = follow.offset(0).z + 4.0f * float(f) / 60.0f; // the box is centred on 0
        CHECK(l.world.z == Approx(z).margin(0.01f));
      }
  }
  // A character standing still: the following camera stays put.
  o.frames = 10;
  Composer still({test::make_track(c)}, o);
  CHECK(still.frame(0).views[0].camera.target == still.frame(9).views[0].camera.target);
}

TEST_CASE("orbit camera turns with the frames and keeps the figure framed", "[render]") {
  auto c = std::make_shared<Character>(test::make_box_character(2));
  ComposeOptions o;
  o.camera = CameraMode::Orbit;
  o.frames = 8;
  Composer comp({test::make_track(c)}, o);
  float y0 = comp.frame(0).views[0].camera.yaw, y2 = comp.frame(2).views[0].camera.yaw;
  CHECK(y2 - y0 == Approx(2 * 6.2831853f / 8).epsilon(1e-4));
  CHECK(comp.frame(0).views[0].camera.distance == comp.frame(5).views[0].camera.distance);
}

TEST_CASE("contact colours are distinct and never red or foot green", "[render]") {
  std::set<std::tuple<int, int, int>> seen;
  for (int id = 0; id < 12; ++id) {
    Rgba c = contact_color(id);
    seen.insert({c.r, c.g, c.b});
    CHECK(color_distance(c, kPenetrationColor) > 80);
    CHECK(color_distance(c, kFootContactColor) > 80);
    for (int other = 0; other < id; ++other)
      CHECK(color_distance(c, contact_color(other)) > 40);
  }
  CHECK(seen.size() == 12);
  CHECK(contact_color(12) == contact_color(0));
  CHECK(contact_color(-1) == contact_color(11));
  CHECK(body_color(0) != body_color(1));
  CHECK(body_color(1) != body_color(2));
}

TEST_CASE("overlay painter: contacts with rings, feet only in contact, penetrations", "[render]") {
  Character c = test::make_box_character(4);
  const int nv = c.mesh.vertex_count(), nt = c.mesh.triangle_count();
  std::vector<int> bottom;
  for (int v = 0; v < nv; ++v)
    if (c.mesh.positions[size_t(v)].y() < 0.01f) bottom.push_back(v);
  OverlayPainter painter(c.mesh, {bottom, {}}, 1);
  OverlayFlags all = OverlayFlags::parse("all");

  FrameOverlay none;
  PaintedOverlay p0 = painter.paint(none, all);
  CHECK(p0.vertex_colors.empty());
  CHECK(p0.triangle_flags.empty());

  FrameOverlay fo;
  fo.contacts = {{3, 0, 5}, {4, nv + 10, -2}}; // the second pair is out of range: ignored
  fo.penetrating_triangles = {1, 2, nt + 5};
  fo.foot_contact = {true, false};
  PaintedOverlay p = painter.paint(fo, all);
  REQUIRE(int(p.vertex_colors.size()) == nv);
  CHECK(p.vertex_colors[0] == contact_color(3));
  CHECK(p.vertex_colors[5] == contact_color(3));
  // A one-ring neighbour of vertex 0 (vertex 1 shares an edge with it) is painted too.
  CHECK(p.vertex_colors[1] == contact_color(3));
  int painted = 0;
  for (auto& col : p.vertex_colors)
    painted += col.a > 0;
  CHECK(painted > 2);
  REQUIRE(int(p.triangle_flags.size()) == nt);
  CHECK(p.triangle_flags[1] == 1);
  CHECK(p.triangle_flags[2] == 1);
  CHECK(p.triangle_flags[0] == 0);
  bool foot_green = false;
  for (int v : bottom)
    foot_green |= p.vertex_colors[size_t(v)] == kFootContactColor;
  CHECK(foot_green);

  OverlayFlags only_pen = OverlayFlags::parse("penetrations");
  PaintedOverlay q = painter.paint(fo, only_pen);
  CHECK(q.vertex_colors.empty());
  CHECK(q.triangle_flags.size() == size_t(nt));
  fo.foot_contact = {false, false};
  fo.contacts.clear();
  CHECK(painter.paint(fo, all).vertex_colors.empty());
}

TEST_CASE("overlay list parsing", "[render]") {
  OverlayFlags f = OverlayFlags::parse("contacts,feet");
  CHECK(f.contacts);
  CHECK(f.feet);
  CHECK_FALSE(f.penetrations);
  CHECK_FALSE(f.labels);
  CHECK_FALSE(f.skeleton);
  CHECK(OverlayFlags::parse("all").skeleton);
  CHECK_FALSE(OverlayFlags::parse("none").labels);
  CHECK_THROWS_WITH(OverlayFlags::parse("contacts,sparkles"), Catch::Contains("sparkles"));
}

TEST_CASE("vertices_weighted_to selects by summed weight", "[render]") {
  Character c = test::make_box_character(4);
  auto upper = vertices_weighted_to(c.skin, {1}, 0.5f);
  auto lower = vertices_weighted_to(c.skin, {0}, 0.5f);
  CHECK(!upper.empty());
  CHECK(!lower.empty());
  for (int v : upper)
    CHECK(c.mesh.positions[size_t(v)].y() >= 0.79f);
  for (int v : lower)
    CHECK(c.mesh.positions[size_t(v)].y() <= 0.81f);
  CHECK(vertices_weighted_to(c.skin, {0, 1}, 0.99f).size() == size_t(c.mesh.vertex_count()));
}

TEST_CASE("fonts: built-in always works, TrueType when present, bad file refused", "[render]") {
  Font b = Font::builtin();
  CHECK(b.is_builtin());
  std::vector<TextQuad> q;
  b.layout("Hi 1", 10, 20, 24, q);
  CHECK(!q.empty());
  for (const auto& t : q) {
    CHECK(t.p0.x >= 10);
    CHECK(t.p0.y >= 20);
  }
  CHECK(b.text_width("abcd", 24) > b.text_width("ab", 24));
  CHECK_THROWS_AS(Font::from_file("/nonexistent/font.ttf"), Error);
  test::TempDir d;
  std::string junk = d.file("junk.ttf");
  FILE* f = std::fopen(junk.c_str(), "wb");
  std::fputs("this is not a font at all, not even close to one; just text", f);
  std::fclose(f);
  CHECK_THROWS_WITH(Font::from_file(junk), Catch::Contains("not a TrueType font"));
  std::string path = Font::find_default_path();
  if (path.empty()) TACTILE_SKIP("no TrueType font installed (fonts-dejavu-core)");
  Font t = Font::from_file(path);
  CHECK_FALSE(t.is_builtin());
  CHECK(t.text_width("WWW", 20) > t.text_width("iii", 20));
  q.clear();
  t.layout("Ag", 0, 0, 20, q);
  REQUIRE(q.size() == 2);
  CHECK(q[0].uv1.x > q[0].uv0.x);
  CHECK(t.white_uv().y > 0.5f);
}

TEST_CASE("every shader is embedded", "[render]") {
  for (const char* name :
       {"skinned.vert", "skinned.frag", "shadow.frag", "ground.vert", "ground.frag", "screen.vert",
        "screen.frag", "solid.frag", "line.vert", "line.frag"}) {
    INFO(name);
    std::string_view s = embedded_shader(name);
    CHECK(s.find("#version 330 core") != std::string_view::npos);
  }
  CHECK(embedded_shader("nope.vert").empty());
}

TEST_CASE("sample_pose interpolates between frames and clamps", "[render]") {
  Character fig = make_test_figure(1.7f, 800);
  Motion m = make_test_motion(fig.skeleton, 10, 10);
  std::vector<Transform> local;
  const int j = fig.skeleton.find("LeftUpLeg");
  REQUIRE(j >= 0);
  sample_pose(fig.skeleton, &m, 0.25, local); // between frames 2 and 3
  Quat expect = m.rotation(2, j).slerp(0.5f, m.rotation(3, j));
  CHECK(local[size_t(j)].rotation.angularDistance(expect) < 1e-4f);
  sample_pose(fig.skeleton, &m, 99.0, local);
  CHECK(local[size_t(j)].rotation.angularDistance(m.rotation(9, j)) < 1e-5f);
  sample_pose(fig.skeleton, nullptr, 1.0, local);
  CHECK(local[size_t(j)].rotation.angularDistance(fig.skeleton.rest[size_t(j)].rotation) < 1e-6f);
}

TEST_CASE("skin_vertex matches CPU skinning of the whole mesh", "[render]") {
  Character fig = make_test_figure(1.7f, 1500);
  Motion m = make_test_motion(fig.skeleton, 20, 30);
  std::vector<Mat4> world, skin;
  forward_kinematics(fig.skeleton, m, 7, world);
  skinning_matrices(fig.skin, world, skin);
  std::vector<Vec3> posed;
  skin_mesh(fig.mesh, fig.skin, skin, posed, nullptr);
  for (int v : {0, 17, fig.mesh.vertex_count() / 2, fig.mesh.vertex_count() - 1})
    CHECK((skin_vertex(fig, skin, v) - posed[size_t(v)]).norm() < 1e-5f);
}

TEST_CASE("bone tubes cover every usable bone and are bound rigidly near the middle", "[render]") {
  Character fig = make_test_figure(1.8f, 5000);
  CHECK(fig.mesh.vertex_count() > 3000);
  CHECK(fig.mesh.vertex_count() < 8000);
  Vec3 lo, hi;
  fig.mesh.bounds(lo, hi);
  CHECK(lo.y() == Approx(0).margin(1e-5));
  CHECK(hi.y() - lo.y() == Approx(1.8f).epsilon(0.08));
  for (size_t v = 0; v < fig.skin.weights.size(); ++v) {
    float s = 0;
    for (float w : fig.skin.weights[v])
      s += w;
    CHECK(s == Approx(1.0f).margin(1e-5));
  }
  for (const auto& t : fig.mesh.triangles)
    for (uint32_t i : t)
      CHECK(i < uint32_t(fig.mesh.vertex_count()));
  Character bare;
  bare.name = "one joint";
  bare.skeleton.names = {"only"};
  bare.skeleton.parents = {-1};
  bare.skeleton.rest.resize(1);
  CHECK_THROWS_AS(build_bone_tubes(bare), Error);
}

TEST_CASE("frame_below keeps the box out of the label rows", "[render]") {
  OrbitCamera cam;
  Bounds b = box({-0.3f, 0.0f, -0.2f}, {0.3f, 1.7f, 0.2f});
  const float w = 400, h = 300, top = 90;
  cam.frame_below(b, w, h, top);
  glm::mat4 vp = cam.view_projection(w / h);
  float min_y = 1e9f, max_y = -1e9f;
  for (int i = 0; i < 8; ++i) {
    glm::vec3 c(i & 1 ? b.max.x : b.min.x, i & 2 ? b.max.y : b.min.y, i & 4 ? b.max.z : b.min.z);
    glm::vec2 px;
    REQUIRE(project_to_pixels(vp, c, w, h, px));
    CHECK(px.x >= 0);
    CHECK(px.x <= w);
    min_y = std::min(min_y, px.y);
    max_y = std::max(max_y, px.y);
  }
  CHECK(min_y >= top);
  CHECK(max_y <= h);
  CHECK(max_y - min_y > 0.75f * (h - top)); // still tight
}
