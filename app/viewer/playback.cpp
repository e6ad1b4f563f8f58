#include "app/viewer/playback.h"

#include <algorithm>
#include <cmath>

namespace tactile::viewer {

void Playback::set_clip(int frames, double fps) {
  frames_ = std::max(frames, 1);
  fps_ = fps > 0 ? fps : 30.0;
  set_time(time_);
}

double Playback::duration() const {
  return (frames_ - 1) / fps_;
}

int Playback::frame() const {
  return std::clamp(int(std::lround(time_ * fps_)), 0, frames_ - 1);
}

void Playback::set_time(double t) {
  time_ = std::isfinite(t) ? std::clamp(t, 0.0, duration()) : 0.0;
}

void Playback::set_frame(int f) {
  set_time(std::clamp(f, 0, frames_ - 1) / fps_);
}

void Playback::step(int n) {
  playing_ = false;
  int f = frame() + n;
  if (loop) f = ((f % frames_) + frames_) % frames_;
  set_frame(f);
}

void Playback::set_playing(bool p) {
  // Play from the start when the clip ended without looping.
  if (p && !playing_ && !loop && frame() == frames_ - 1) time_ = 0.0;
  playing_ = p;
}

void Playback::advance(double dt) {
  if (!playing_ || !(dt > 0)) return;
  const double d = duration();
  if (d <= 0) return;
  double t = time_ + dt * speed;
  if (t > d) {
    if (loop) {
      t = std::fmod(t, d + 1.0 / fps_); // the last frame shows for one frame time too
      if (t > d) t = d;
    } else {
      t = d;
      playing_ = false;
    }
  }
  time_ = t;
}

} // namespace tactile::viewer
