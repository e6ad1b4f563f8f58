// From "what to show" to a Scene per frame: tracks (a character, its motion, its overlays and
// label) are laid out side by side in one view or in a grid of labelled cells, framed by a camera
// preset, and posed at any time. Shared by `tactile render` and the viewer; pure CPU (tests check
// layouts, cameras and overlays without GL).
//
// Layout rules: in a row, tracks go left to right in order (the source first), each spaced by its
// bounding box swept over the whole motion plus a gap, so moving characters never overlap; each
// character's bind pose is lifted so its lowest vertex stands on the floor (y = 0). In a grid,
// each track has its own cell (cells chosen to make figures as large as possible) and camera.
#pragma once

#include "engine/core/model.h"
#include "engine/render/bounds.h"
#include "engine/render/colors.h"
#include "engine/render/scene.h"

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace tactile::render {

/// One character to show, with what to draw on it.
struct Track {
  std::shared_ptr<const Character> character;    ///< must have a mesh (see build_bone_tubes)
  std::shared_ptr<const Motion> motion;          ///< null: the rest pose
  int mesh = -1;                                 ///< Renderer::upload id of `character`
  std::string label;                             ///< e.g. "source", "bulky / copy"
  std::vector<std::string> notes;                ///< metric lines drawn under the label
  std::vector<FrameOverlay> overlays;            ///< per motion frame (nearest used), or empty
  std::array<std::vector<int>, 2> foot_vertices; ///< painted when that foot is in contact
  int color_index = -1; ///< body_color index; -1 = by position (0 for the first track)
};

enum class Layout { Auto, Row, Grid };
enum class CameraMode { Front, Side, Orbit };

struct ComposeOptions {
  int width = 1280, height = 720; ///< framebuffer size in pixels
  float fps = 30.0f;              ///< output frame rate
  int frames = 0;                 ///< 0: the longest motion's duration at fps (at least 1)
  Layout layout = Layout::Auto;   ///< Auto: a row for up to 4 tracks, a grid beyond
  CameraMode camera = CameraMode::Front;
  /// The yaw (radians about +Y) the front view looks from: the way the characters face (0: +Z;
  /// pi/2 for a figure facing +X). Side is a quarter turn from it; rows run along its right.
  float front_yaw = 0.0f;
  /// The camera follows its characters over the floor (any preset): framed on the largest
  /// extent they take at one instant instead of their whole path, moved with their centre (the
  /// bounds' centre sampled 4 times per second, linearly in between); row labels ride over
  /// each character's current place. For clips that travel (a long walk fills a static frame
  /// with floor). Off: one fixed camera per cell framing the whole motion.
  bool follow = false;
  OverlayFlags overlays;
  bool frame_counter = true; ///< "frame i/N" in the bottom-right corner
};

/// A viewport of the layout and the tracks it shows.
struct Cell {
  int x = 0, y = 0, width = 0, height = 0; ///< pixels, origin top-left
  std::vector<int> tracks;
  Bounds bounds;      ///< swept bounds of its tracks, placement included
  OrbitCamera camera; ///< start camera (the orbit mode turns it; follow moves it)
  /// ComposeOptions::follow: the centre of its tracks' bounds (placement included) at
  /// follow_times, and the camera's place at time 0 is framed on path[0].
  std::vector<glm::vec3> path;
  /// The box its camera frames: `bounds`, or following, one instant's extent at time 0.
  Bounds framed;
};

/// Samples a motion at time t seconds (clamped to the clip), interpolating between frames
/// (slerp/lerp). A null motion gives the rest pose.
void sample_pose(const Skeleton& s, const Motion* m, double t, std::vector<Transform>& local);

/// Linear blend skinning of one vertex with skinning matrices (for line end points).
Vec3 skin_vertex(const Character& c, const std::vector<Mat4>& skinning, int v);

/// The size each track is drawn at, as a factor of its file's: 1 for every character from 0.1 to
/// 20 units tall (a small creature, a giant and every body keep their proportions), and for all
/// when none is of body size (0.5-5 m); a character far outside that (a file in centimetres,
/// 180 units tall) beside one of body size is drawn scaled by the power of ten nearest the
/// median height of those of body size (x0.01: 1.8 m), or to that median where the power of
/// ten leaves the body range, so both can be seen. Display only: figures, motion and output
/// keep the file's units.
std::vector<float> display_scales(const std::vector<float>& heights);

/// The note a track drawn at scale k shows first ("drawn x0.01, 180 units tall in its file");
/// "" for k = 1.
std::string display_scale_note(float scale, float height);

/// Grid shape for n cells in a w x h frame whose content has aspect `content_aspect`
/// (width/height of one figure): returns {columns, rows} maximising the figure size.
std::array<int, 2> grid_shape(int n, int w, int h, float content_aspect);

class Composer {
public:
  /// Precomputes swept bounds, placement, cells and cameras. Throws tactile::Error when there is
  /// no track, a track has no mesh, or a motion's joint count differs from its skeleton's.
  Composer(std::vector<Track> tracks, ComposeOptions options);

  int frame_count() const { return frames_; }
  double time_of(int frame) const { return frame / double(options_.fps); }
  /// The scene at output frame i (0 <= i < frame_count(); clamped otherwise).
  Scene frame(int i) const;
  /// The scene at time t seconds; orbit_turns (0..1) turns orbit cameras.
  Scene at_time(double t, double orbit_turns = 0.0, int frame_label = -1) const;

  const std::vector<Track>& tracks() const { return tracks_; }
  /// Renderer ids are set after construction: track i gets mesh id ids[i].
  void set_mesh_ids(const std::vector<int>& ids);
  /// Changes which overlays are drawn (the viewer's toggles); layout and cameras are kept.
  void set_overlays(const OverlayFlags& flags) { options_.overlays = flags; }
  /// Replaces track i's motion and overlays (e.g. one re-solved frame) keeping the layout,
  /// bounds and cameras. The motion must have the skeleton's joint count (tactile::Error
  /// otherwise); an index out of range is ignored.
  void update_track(int i, std::shared_ptr<const Motion> motion,
                    std::vector<FrameOverlay> overlays);
  const std::vector<Cell>& cells() const { return cells_; }
  /// The camera of cell `c` at time t seconds (before the orbit turn): the cell's camera,
  /// moved along its path when following.
  OrbitCamera camera_at(int c, double t) const;
  /// Placement offset of track i (added to its world positions).
  glm::vec3 offset(int track) const { return offsets_[size_t(track)]; }
  /// Bounds of track i swept over its motion, in its own coordinates at its display scale
  /// (before placement).
  const Bounds& swept_bounds(int track) const { return swept_[size_t(track)]; }
  /// The factor track i is drawn at (display_scales).
  float display_scale(int track) const { return scales_[size_t(track)]; }
  Layout layout() const { return layout_; }
  const ComposeOptions& options() const { return options_; }

private:
  /// Track i's notes, display_scale_note first when it is drawn scaled.
  std::vector<std::string> notes_of(int track) const;

  std::vector<Track> tracks_;
  ComposeOptions options_;
  Layout layout_ = Layout::Row;
  int frames_ = 1;
  std::vector<Bounds> swept_;
  std::vector<double> follow_times_;          ///< sample times of the follow paths
  std::vector<std::vector<glm::vec3>> heads_; ///< follow: per track, top centre per sample
  std::vector<glm::vec3> offsets_;
  std::vector<float> scales_; ///< display_scales of the tracks' heights
  std::vector<Cell> cells_;
  std::vector<OverlayPainter> painters_;
  float typical_height_ = 1.0f;
};

} // namespace tactile::render
