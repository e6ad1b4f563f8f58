#include "engine/render/compose.h"

#include "engine/core/error.h"
#include "engine/core/kinematics.h"
#include "engine/render/font.h"
#include "engine/render/label_layout.h"

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace tactile::render {

namespace {

// Glyph size of a grid cell's title; its figure lines are 0.8 of it.
float grid_label_size(float cell_height) {
  return std::clamp(cell_height / 18.0f, 13.0f, 24.0f);
}

// The font whose widths grid cells are laid out with: the default one, which the renderer draws
// with unless given another.
const Font& measuring_font() {
  static const Font font = Font::load_default();
  return font;
}

// Pixels a corner line of a cell of this width may take (from x = 10, its backdrop included).
float corner_room(float cell_width, float size) {
  return cell_width - 10.0f - std::max(3.0f, size * 0.2f) - 4.0f;
}

// A grid cell's title size: grid_label_size, smaller (down to 9 px) for a title wider than
// the cell ("male_base_mesh / network+eso" in a sixth of 1280 px).
float grid_title_size(const Track& t, float cell_width, float cell_height) {
  const float size = grid_label_size(cell_height);
  const float w = measuring_font().text_width(t.label, size);
  const float room = corner_room(cell_width, size);
  return w > room && w > 0 ? std::max(9.0f, size * room / w) : size;
}

// A grid cell's figure lines, each broken at its double spaces where wider than the cell.
std::vector<std::string> grid_note_lines(const std::vector<std::string>& notes, float cell_width,
                                         float cell_height) {
  const float size = grid_label_size(cell_height) * 0.8f;
  std::vector<std::string> lines;
  for (const std::string& note : notes)
    for (std::string& l :
         wrap_label_line(note, corner_room(cell_width, size), [&](const std::string& s) {
           return measuring_font().text_width(s, size);
         }))
      lines.push_back(std::move(l));
  return lines;
}

constexpr float kTwoPi = 6.2831853f;

glm::vec3 to_glm(const Vec3& v) {
  return {v.x(), v.y(), v.z()};
}

// A "nice" grid spacing (1, 2 or 5 times a power of ten) of about a seventh of the height.
float nice_spacing(float height) {
  float raw = std::max(height, 1e-3f) / 7.0f;
  float p = std::pow(10.0f, std::floor(std::log10(raw)));
  float m = raw / p;
  return (m < 1.5f ? 1.0f : m < 3.5f ? 2.0f : m < 7.5f ? 5.0f : 10.0f) * p;
}

glm::vec3 rotate_y(const glm::vec3& v, float yaw) {
  float c = std::cos(yaw), s = std::sin(yaw);
  return {c * v.x + s * v.z, v.y, -s * v.x + c * v.z};
}

// Linear interpolation of samples taken at `times` (increasing), clamped at the ends.
glm::vec3 lerp_samples(const std::vector<double>& times, const std::vector<glm::vec3>& v,
                       double t) {
  if (v.empty()) return glm::vec3(0);
  if (t <= times.front() || v.size() == 1) return v.front();
  if (t >= times.back()) return v.back();
  const size_t k = size_t(std::upper_bound(times.begin(), times.end(), t) - times.begin());
  const double a = (t - times[k - 1]) / std::max(times[k] - times[k - 1], 1e-12);
  return glm::mix(v[k - 1], v[k], float(a));
}

Light light_for(float yaw) {
  Light l;
  l.key_dir = rotate_y({-0.5f, 0.8f, 0.6f}, yaw);
  l.fill_dir = rotate_y({0.7f, 0.3f, 0.5f}, yaw);
  l.rim_dir = rotate_y({0.3f, 0.6f, -0.9f}, yaw);
  return l;
}

std::string file_of(const Character& c) {
  return c.source_path.empty() ? c.name : c.source_path;
}

} // namespace

void sample_pose(const Skeleton& s, const Motion* m, double t, std::vector<Transform>& local) {
  const int nj = s.size();
  local.resize(size_t(nj));
  if (!m || m->frames <= 0) {
    for (int j = 0; j < nj; ++j)
      local[size_t(j)] = s.rest[size_t(j)];
    return;
  }
  double f = std::clamp(t * double(m->fps), 0.0, double(m->frames - 1));
  int f0 = int(std::floor(f));
  int f1 = std::min(f0 + 1, m->frames - 1);
  float a = float(f - f0);
  for (int j = 0; j < nj; ++j) {
    Transform& o = local[size_t(j)];
    o.translation = (1 - a) * m->translation(f0, j) + a * m->translation(f1, j);
    o.rotation = m->rotation(f0, j).slerp(a, m->rotation(f1, j)).normalized();
    o.scale = (1 - a) * m->scale(f0, j) + a * m->scale(f1, j);
  }
}

Vec3 skin_vertex(const Character& c, const std::vector<Mat4>& skinning, int v) {
  const Vec3& p = c.mesh.positions[size_t(v)];
  if (c.skin.joints.empty()) return (skinning[0] * p.homogeneous()).head<3>();
  Vec3 out = Vec3::Zero();
  for (int k = 0; k < Skin::kMaxInfluences; ++k) {
    float w = c.skin.weights[size_t(v)][size_t(k)];
    if (w == 0.0f) continue;
    out += w * (skinning[size_t(c.skin.joints[size_t(v)][size_t(k)])] * p.homogeneous()).head<3>();
  }
  return out;
}

std::vector<float> display_scales(const std::vector<float>& heights) {
  constexpr float lo = 0.5f, hi = 5.0f; // body sizes in metres (as the retargeter's solve range)
  // Drawn as they are unless clearly in other units: a 0.45 m creature or a 6 m giant keeps its
  // size; 180 units (centimetres) or 0.018 do not.
  constexpr float shown_lo = 0.1f, shown_hi = 20.0f;
  std::vector<float> inside;
  for (float h : heights)
    if (h >= lo && h <= hi) inside.push_back(h);
  std::vector<float> k(heights.size(), 1.0f);
  if (inside.empty()) return k;
  std::sort(inside.begin(), inside.end());
  const size_t m = inside.size() / 2;
  const float median = inside.size() % 2 ? inside[m] : 0.5f * (inside[m - 1] + inside[m]);
  for (size_t i = 0; i < heights.size(); ++i)
    if (std::isfinite(heights[i]) && heights[i] > 0 &&
        (heights[i] < shown_lo || heights[i] > shown_hi)) {
      // A power of ten first (a file in centimetres or millimetres keeps its real size).
      const float ten = std::pow(10.0f, std::round(std::log10(median / heights[i])));
      k[i] = ten * heights[i] >= lo && ten * heights[i] <= hi ? ten : median / heights[i];
    }
  return k;
}

std::string display_scale_note(float scale, float height) {
  if (scale == 1.0f) return "";
  char buf[96];
  std::snprintf(buf, sizeof buf, "drawn x%.3g, %.3g units tall in its file", double(scale),
                double(height));
  return buf;
}

std::array<int, 2> grid_shape(int n, int w, int h, float content_aspect) {
  n = std::max(n, 1);
  content_aspect = std::max(content_aspect, 0.05f);
  std::array<int, 2> best{n, 1};
  float best_scale = -1;
  for (int cols = 1; cols <= n; ++cols) {
    int rows = (n + cols - 1) / cols;
    float cw = float(w) / cols, ch = float(h) / rows;
    float scale = std::min(cw / content_aspect, ch); // figure height that fits a cell
    if (scale > best_scale * 1.0001f) {
      best_scale = scale;
      best = {cols, rows};
    }
  }
  return best;
}

Composer::Composer(std::vector<Track> tracks, ComposeOptions options)
    : tracks_(std::move(tracks)), options_(options) {
  if (tracks_.empty()) throw Error("render: nothing to show (no track)");
  if (!(options_.fps > 0)) throw Error("render: the frame rate must be positive");
  const int n = int(tracks_.size());
  double duration = 0;
  for (const Track& t : tracks_) {
    if (!t.character) throw Error("render: a track has no character");
    const Character& c = *t.character;
    if (!c.has_mesh()) throw Error(file_of(c), "has no mesh to draw");
    if (t.motion) {
      if (t.motion->joints != c.skeleton.size())
        throw Error(file_of(c), "motion '" + t.motion->name + "' has " +
                                    std::to_string(t.motion->joints) + " joints, the skeleton " +
                                    std::to_string(c.skeleton.size()));
      if (t.motion->frames > 1) // in double: 138 / 30.0f * 30 is 137.99999
        duration = std::max(duration, double(t.motion->frames - 1) / double(t.motion->fps));
    }
  }
  frames_ = options_.frames > 0 ? options_.frames
                                : std::max(1, int(std::floor(duration * options_.fps + 1e-3)) + 1);

  // Bounds swept over each motion (up to 24 sampled poses, CPU skinning).
  swept_.resize(size_t(n));
  std::vector<Transform> local;
  std::vector<Mat4> world, skin;
  std::vector<Vec3> pos;
  {
    std::vector<float> heights;
    for (const Track& t : tracks_)
      heights.push_back(t.character->height());
    scales_ = display_scales(heights);
  }
  float max_h = 0;
  for (int i = 0; i < n; ++i) {
    const Track& t = tracks_[size_t(i)];
    const Character& c = *t.character;
    const Motion* m = t.motion.get();
    const float scale = scales_[size_t(i)];
    int samples = m && m->frames > 1 ? std::min(24, m->frames) : 1;
    for (int k = 0; k < samples; ++k) {
      double time = samples > 1 ? m->duration() * k / double(samples - 1) : 0.0;
      sample_pose(c.skeleton, m, time, local);
      forward_kinematics(c.skeleton, local, world);
      skinning_matrices(c.skin, world, skin);
      skin_mesh(c.mesh, c.skin, skin, pos, nullptr);
      for (const Vec3& p : pos)
        swept_[size_t(i)].extend(scale * to_glm(p));
    }
    max_h = std::max(max_h, scale * c.height());
  }
  typical_height_ = std::max(max_h, 1e-3f);

  // Follow: each track's bounds 4 times per second (a vertex subsample is enough to frame).
  std::vector<std::vector<Bounds>> instant;
  if (options_.follow) {
    const int count = std::clamp(int(std::ceil(duration * 4.0)) + 1, 2, 400);
    for (int k = 0; k < count; ++k)
      follow_times_.push_back(duration * k / double(count - 1));
    instant.resize(size_t(n));
    heads_.resize(size_t(n));
    for (int i = 0; i < n; ++i) {
      const Track& t = tracks_[size_t(i)];
      const Character& c = *t.character;
      const int stride = std::max(1, c.mesh.vertex_count() / 4000);
      for (double time : follow_times_) {
        sample_pose(c.skeleton, t.motion.get(), time, local);
        forward_kinematics(c.skeleton, local, world);
        skinning_matrices(c.skin, world, skin);
        Bounds b;
        for (int v = 0; v < c.mesh.vertex_count(); v += stride)
          b.extend(scales_[size_t(i)] * to_glm(skin_vertex(c, skin, v)));
        instant[size_t(i)].push_back(b);
        heads_[size_t(i)].push_back({b.center().x, b.max.y, b.center().z});
      }
    }
  }

  // Placement: lift each bind pose onto the floor; in a row, pack left to right and centre.
  offsets_.assign(size_t(n), glm::vec3(0));
  for (int i = 0; i < n; ++i) {
    Vec3 lo, hi;
    tracks_[size_t(i)].character->mesh.bounds(lo, hi);
    offsets_[size_t(i)].y = -scales_[size_t(i)] * float(lo.y());
  }
  layout_ =
      options_.layout == Layout::Auto ? (n <= 4 ? Layout::Row : Layout::Grid) : options_.layout;
  const bool orbit = options_.camera == CameraMode::Orbit;
  const float start_yaw =
      options_.front_yaw + (options_.camera == CameraMode::Side ? 1.5707963f : 0.0f);
  // Frames box b in a w x h viewport below `top` pixels of labels.
  auto make_camera = [&](const Bounds& b, float w, float h, float top) {
    OrbitCamera cam;
    cam.front_yaw = options_.front_yaw;
    cam.yaw = start_yaw;
    if (!orbit) {
      cam.frame_below(b, w, h, top);
      return cam;
    }
    // Orbit: the distance that fits every yaw of the turn.
    float d = 0;
    glm::vec3 target = cam.target;
    for (int k = 0; k < 12; ++k) {
      cam.yaw = start_yaw + kTwoPi * k / 12.0f;
      cam.frame_below(b, w, h, top);
      if (cam.distance > d) {
        d = cam.distance;
        target = cam.target;
      }
    }
    cam.yaw = start_yaw;
    cam.distance = d;
    cam.target = target;
    return cam;
  };
  // The box a cell's camera frames: its swept bounds, or when following the largest extent
  // its tracks take at one instant, placed at time 0 (the path then moves the camera).
  auto framed_box = [&](Cell& cell) {
    cell.framed = cell.bounds;
    if (!options_.follow) return cell.bounds;
    glm::vec3 extent(0);
    float lo = std::numeric_limits<float>::max(), hi = -lo;
    for (size_t k = 0; k < follow_times_.size(); ++k) {
      Bounds u;
      for (int i : cell.tracks)
        u.extend(instant[size_t(i)][k].translated(offsets_[size_t(i)]));
      cell.path.push_back(u.center());
      extent = glm::max(extent, u.size());
      lo = std::min(lo, u.min.y);
      hi = std::max(hi, u.max.y);
    }
    const glm::vec3 c0 = cell.path.front();
    Bounds box;
    box.extend(glm::vec3(c0.x - 0.5f * extent.x, lo, c0.z - 0.5f * extent.z));
    box.extend(glm::vec3(c0.x + 0.5f * extent.x, hi, c0.z + 0.5f * extent.z));
    cell.framed = box;
    return box;
  };
  // Label block heights (see at_time): a row puts them above the heads, a grid in the corner.
  auto label_px = [&](int track, float view_w, float view_h, bool in_grid) {
    if (!options_.overlays.labels) return 0.0f;
    const Track& t = tracks_[size_t(track)];
    const std::vector<std::string> all = notes_of(track);
    const int notes = in_grid ? int(grid_note_lines(all, view_w, view_h).size()) : int(all.size());
    int lines = (t.label.empty() ? 0 : 1) + notes;
    if (lines == 0) return 0.0f;
    float size = in_grid ? grid_label_size(view_h) : std::clamp(view_h / 32.0f, 13.0f, 24.0f);
    return 10.0f + size * 1.5f + float(lines - 1) * size * 0.8f * 1.45f;
  };
  if (layout_ == Layout::Row) {
    // Left to right as the start camera sees it: along its right vector in the floor plane
    // (+X for the front view, -Z for the side view).
    OrbitCamera start;
    start.yaw = start_yaw;
    glm::vec3 axis = glm::normalize(glm::cross(glm::vec3(0, 1, 0), start.back()));
    const float gap = 0.25f * typical_height_;
    float cursor = 0;
    std::vector<float> along(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      const Bounds& b = swept_[size_t(i)];
      float c = glm::dot(b.center(), axis), r = glm::dot(b.size() * 0.5f, glm::abs(axis));
      along[size_t(i)] = cursor - (c - r);
      cursor = along[size_t(i)] + c + r + gap;
    }
    float total = cursor - gap;
    if (options_.follow) {
      // Following, the tracks travel together: each is placed the gap beyond its left
      // neighbour at every sampled instant, not beyond its neighbour's whole path.
      auto span = [&](int i, size_t k) {
        const Bounds& b = instant[size_t(i)][k];
        const float c = glm::dot(b.center(), axis), r = glm::dot(b.size() * 0.5f, glm::abs(axis));
        return std::array<float, 2>{c - r, c + r};
      };
      along[0] = 0;
      for (int i = 1; i < n; ++i) {
        float o = -std::numeric_limits<float>::max();
        for (size_t k = 0; k < follow_times_.size(); ++k)
          o = std::max(o, along[size_t(i - 1)] + span(i - 1, k)[1] + gap - span(i, k)[0]);
        along[size_t(i)] = o;
      }
      const float lo = along[0] + span(0, 0)[0], hi = along[size_t(n - 1)] + span(n - 1, 0)[1];
      for (float& a : along)
        a -= lo; // the group spans [0, total] at time 0, as without following
      total = hi - lo;
    }
    for (int i = 0; i < n; ++i) {
      glm::vec3 d = axis * (along[size_t(i)] - total * 0.5f);
      offsets_[size_t(i)].x += d.x;
      offsets_[size_t(i)].z += d.z;
    }
    Cell cell;
    cell.width = options_.width;
    cell.height = options_.height;
    for (int i = 0; i < n; ++i) {
      cell.tracks.push_back(i);
      cell.bounds.extend(swept_[size_t(i)].translated(offsets_[size_t(i)]));
    }
    float top = 0;
    for (int i = 0; i < n; ++i)
      top = std::max(top, label_px(i, float(options_.width), float(options_.height), false));
    cell.camera = make_camera(framed_box(cell), float(options_.width), float(options_.height), top);
    cells_.push_back(cell);
  } else {
    float content_aspect = 0.6f;
    for (int i = 0; i < n; ++i) {
      glm::vec3 s = swept_[size_t(i)].size();
      // The width the start camera sees (x for the front view of a +Z figure, z for its side).
      float wdt = std::abs(std::cos(start_yaw)) * s.x + std::abs(std::sin(start_yaw)) * s.z;
      if (orbit) wdt = std::max(s.x, s.z);
      content_aspect = std::max(content_aspect, wdt / std::max(s.y, 1e-3f));
    }
    auto [cols, rows] = grid_shape(n, options_.width, options_.height, content_aspect);
    for (int i = 0; i < n; ++i) {
      int cx = i % cols, cy = i / cols;
      Cell cell;
      cell.x = options_.width * cx / cols;
      cell.y = options_.height * cy / rows;
      cell.width = options_.width * (cx + 1) / cols - cell.x;
      cell.height = options_.height * (cy + 1) / rows - cell.y;
      // A one-pixel gap between cells (the scene's clear colour) separates them.
      if (cx > 0) ++cell.x, --cell.width;
      if (cy > 0) ++cell.y, --cell.height;
      cell.tracks = {i};
      cell.bounds = swept_[size_t(i)].translated(offsets_[size_t(i)]);
      cells_.push_back(cell);
    }
    // One scale for every cell, as in a row: each frames a box of the largest cell's extent
    // standing on its own floor (so a child stays smaller than an adult, the same body in two
    // cells the same size), below the tallest label block.
    std::vector<Bounds> boxes;
    glm::vec3 extent(0.0f);
    float top = 0.0f;
    for (int i = 0; i < n; ++i) {
      Cell& cell = cells_[size_t(i)];
      boxes.push_back(framed_box(cell));
      extent = glm::max(extent, boxes.back().size());
      top = std::max(top, label_px(i, float(cell.width), float(cell.height), true));
    }
    for (int i = 0; i < n; ++i) {
      Cell& cell = cells_[size_t(i)];
      const glm::vec3 c = boxes[size_t(i)].center();
      Bounds common;
      common.extend(
          glm::vec3(c.x - 0.5f * extent.x, boxes[size_t(i)].min.y, c.z - 0.5f * extent.z));
      common.extend(glm::vec3(c.x + 0.5f * extent.x, boxes[size_t(i)].min.y + extent.y,
                              c.z + 0.5f * extent.z));
      cell.camera = make_camera(common, float(cell.width), float(std::max(cell.height, 1)), top);
    }
  }

  painters_.reserve(size_t(n));
  for (const Track& t : tracks_)
    painters_.emplace_back(t.character->mesh, t.foot_vertices);
}

std::vector<std::string> Composer::notes_of(int track) const {
  const Track& t = tracks_[size_t(track)];
  const float k = scales_[size_t(track)];
  if (k == 1.0f) return t.notes;
  std::vector<std::string> notes{display_scale_note(k, t.character->height())};
  notes.insert(notes.end(), t.notes.begin(), t.notes.end());
  return notes;
}

void Composer::set_mesh_ids(const std::vector<int>& ids) {
  for (size_t i = 0; i < tracks_.size() && i < ids.size(); ++i)
    tracks_[i].mesh = ids[i];
}

void Composer::update_track(int i, std::shared_ptr<const Motion> motion,
                            std::vector<FrameOverlay> overlays) {
  if (i < 0 || i >= int(tracks_.size())) return;
  Track& t = tracks_[size_t(i)];
  if (motion && motion->joints != t.character->skeleton.size())
    throw Error(file_of(*t.character),
                "motion '" + motion->name + "' has " + std::to_string(motion->joints) +
                    " joints, the skeleton " + std::to_string(t.character->skeleton.size()));
  t.motion = std::move(motion);
  t.overlays = std::move(overlays);
}

OrbitCamera Composer::camera_at(int c, double t) const {
  const Cell& cell = cells_[size_t(c)];
  OrbitCamera cam = cell.camera;
  if (!cell.path.empty()) {
    const glm::vec3 d = lerp_samples(follow_times_, cell.path, t) - cell.path.front();
    cam.target.x += d.x;
    cam.target.z += d.z;
  }
  return cam;
}

Scene Composer::frame(int i) const {
  i = std::clamp(i, 0, frames_ - 1);
  double turns = frames_ > 1 ? double(i) / double(frames_) : 0.0;
  return at_time(time_of(i), turns, i);
}

Scene Composer::at_time(double t, double orbit_turns, int frame_label) const {
  Scene scene;
  const OverlayFlags& ov = options_.overlays;
  const bool grid = layout_ == Layout::Grid;
  std::vector<Transform> local;
  std::vector<Mat4> world, skin;
  for (size_t ci = 0; ci < cells_.size(); ++ci) {
    const Cell& cell = cells_[ci];
    View v;
    v.x = cell.x;
    v.y = cell.y;
    v.width = cell.width;
    v.height = cell.height;
    v.camera = camera_at(int(ci), t);
    v.light = light_for(cell.camera.yaw);
    if (options_.camera == CameraMode::Orbit) v.camera.yaw += float(kTwoPi * orbit_turns);
    glm::vec3 c =
        cell.path.empty() ? cell.bounds.center() : lerp_samples(follow_times_, cell.path, t);
    const glm::vec3 sz = cell.bounds.size();
    v.ground.height = 0.0f;
    v.ground.center_xz = {c.x, c.z};
    v.ground.grid_spacing = nice_spacing(typical_height_);
    v.ground.fade_radius = std::max(3.0f * typical_height_, 1.2f * std::max(sz.x, sz.z));
    LineBatch contact_lines, skeleton_lines;
    contact_lines.width_px = 2.5f;
    contact_lines.on_top = true;
    skeleton_lines.width_px = 2.0f;
    skeleton_lines.on_top = true;
    for (int ti : cell.tracks) {
      const Track& tr = tracks_[size_t(ti)];
      const Character& ch = *tr.character;
      const glm::vec3 off = offsets_[size_t(ti)];
      sample_pose(ch.skeleton, tr.motion.get(), t, local);
      forward_kinematics(ch.skeleton, local, world);
      const float k = scales_[size_t(ti)];
      Mat4 place = Mat4::Identity();
      place.block<3, 3>(0, 0) *= k;
      place.block<3, 1>(0, 3) = Vec3(off.x, off.y, off.z);
      for (auto& w : world)
        w = place * w;
      skinning_matrices(ch.skin, world, skin);
      Instance in;
      in.mesh = tr.mesh;
      in.skinning = skin;
      in.body = body_color(tr.color_index >= 0 ? tr.color_index : ti);
      const FrameOverlay* fo = nullptr;
      if (!tr.overlays.empty()) {
        int mf = tr.motion ? int(std::lround(std::clamp(t * tr.motion->fps, 0.0,
                                                        double(tr.motion->frames - 1))))
                           : 0;
        fo = &tr.overlays[size_t(std::min<int>(mf, int(tr.overlays.size()) - 1))];
        PaintedOverlay p = painters_[size_t(ti)].paint(*fo, ov);
        in.vertex_colors = std::move(p.vertex_colors);
        in.triangle_flags = std::move(p.triangle_flags);
      }
      // Soft contact blob under the character (fainter as it leaves the floor).
      glm::vec3 centroid(0), lowest(1e30f);
      for (const auto& w : world) {
        glm::vec3 p(w(0, 3), w(1, 3), w(2, 3));
        centroid += p;
        lowest = glm::min(lowest, p);
      }
      centroid /= float(std::max<size_t>(world.size(), 1));
      float h = std::max(k * ch.height(), 1e-3f);
      float lift = std::clamp(lowest.y / (0.5f * h), 0.0f, 1.0f);
      v.ground.blobs.push_back({{centroid.x, centroid.z}, 0.28f * h, 0.32f * (1.0f - 0.7f * lift)});
      if (fo && ov.contacts)
        for (const ContactMark& cm : fo->contacts) {
          if (cm.a < 0 || cm.b < 0 || cm.a >= ch.mesh.vertex_count() ||
              cm.b >= ch.mesh.vertex_count())
            continue;
          contact_lines.points.push_back(to_glm(skin_vertex(ch, skin, cm.a)));
          contact_lines.points.push_back(to_glm(skin_vertex(ch, skin, cm.b)));
          contact_lines.colors.push_back(contact_color(cm.id));
        }
      if (ov.skeleton)
        for (int j = 0; j < ch.skeleton.size(); ++j) {
          int p = ch.skeleton.parents[size_t(j)];
          if (p < 0) continue;
          skeleton_lines.points.push_back(
              {world[size_t(p)](0, 3), world[size_t(p)](1, 3), world[size_t(p)](2, 3)});
          skeleton_lines.points.push_back(
              {world[size_t(j)](0, 3), world[size_t(j)](1, 3), world[size_t(j)](2, 3)});
          skeleton_lines.colors.push_back(kSkeletonColor);
        }
      v.instances.push_back(std::move(in));
      if (ov.labels && !grid) {
        const Bounds b = swept_[size_t(ti)].translated(off);
        glm::vec3 top((b.min.x + b.max.x) * 0.5f, b.max.y, (b.min.z + b.max.z) * 0.5f);
        if (!heads_.empty()) { // over the character's current place, at a steady height
          const glm::vec3 h = lerp_samples(follow_times_, heads_[size_t(ti)], t) + off;
          top.x = h.x;
          top.z = h.z;
        }
        float size = std::clamp(v.height / 32.0f, 13.0f, 24.0f);
        std::vector<std::string> lines;
        if (!tr.label.empty()) lines.push_back(tr.label);
        const std::vector<std::string> notes = notes_of(ti);
        lines.insert(lines.end(), notes.begin(), notes.end());
        for (size_t k = 0; k < lines.size(); ++k) {
          Label l;
          l.text = lines[k];
          l.anchored = true;
          l.world = top;
          l.align = Align::Center;
          l.size_px = k == 0 ? size : size * 0.8f;
          // Lines stack upwards so that the last one sits just above the head.
          float up = 0;
          for (size_t q = k + 1; q < lines.size(); ++q)
            up += size * 0.8f * 1.45f;
          l.offset_px = {0.0f, -up};
          v.labels.push_back(l);
        }
      }
      if (ov.labels && grid) {
        float size = grid_label_size(float(v.height));
        float y = 8.0f;
        if (!tr.label.empty()) {
          Label l;
          l.text = tr.label;
          l.pixel = {10.0f, y};
          l.size_px = grid_title_size(tr, float(v.width), float(v.height));
          v.labels.push_back(l);
          y += size * 1.5f;
        }
        for (std::string& note : grid_note_lines(notes_of(ti), float(v.width), float(v.height))) {
          Label l;
          l.text = std::move(note);
          l.pixel = {10.0f, y};
          l.size_px = size * 0.8f;
          v.labels.push_back(l);
          y += size * 0.8f * 1.45f;
        }
      }
    }
    if (!contact_lines.points.empty()) v.lines.push_back(std::move(contact_lines));
    if (!skeleton_lines.points.empty()) v.lines.push_back(std::move(skeleton_lines));
    scene.views.push_back(std::move(v));
  }
  if (options_.frame_counter && frame_label >= 0) {
    Label l;
    char buf[64];
    std::snprintf(buf, sizeof buf, "frame %d/%d  %.2f s", frame_label + 1, frames_, t);
    l.text = buf;
    l.size_px = std::clamp(options_.height / 45.0f, 11.0f, 18.0f);
    l.pixel = {float(options_.width) - 10.0f, float(options_.height) - l.size_px - 8.0f};
    l.align = Align::Right;
    scene.labels.push_back(l);
  }
  return scene;
}

} // namespace tactile::render
