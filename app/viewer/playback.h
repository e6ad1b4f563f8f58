// The viewer's timeline: current time of a clip of `frames` frames at `fps`, play/pause, speed,
// loop and frame stepping. Pure logic (no window): the viewer calls advance(dt) once per drawn
// frame with the wall time elapsed.
#pragma once

namespace tactile::viewer {

class Playback {
public:
  /// A clip of `frames` (>= 1) frames at `fps` (> 0). Keeps the current frame when possible.
  void set_clip(int frames, double fps);
  int frames() const { return frames_; }
  double fps() const { return fps_; }
  /// Clip length in seconds ((frames - 1) / fps).
  double duration() const;

  double time() const { return time_; }
  /// The frame shown: time * fps rounded to the nearest, in [0, frames - 1].
  int frame() const;
  void set_time(double t);
  void set_frame(int f);
  /// Moves by n frames (negative = back), wrapping when looping, clamping otherwise; pauses.
  void step(int n);

  bool playing() const { return playing_; }
  void set_playing(bool p);
  void toggle() { set_playing(!playing_); }
  float speed = 1.0f; ///< playback rate (1 = real time)
  bool loop = true;

  /// Advances by dt seconds of wall time when playing: wraps at the end when looping, else
  /// stops on the last frame.
  void advance(double dt);

private:
  int frames_ = 1;
  double fps_ = 30.0, time_ = 0.0;
  bool playing_ = false;
};

} // namespace tactile::viewer
