#include "app/viewer/session.h"

#include "app/viewer/result_overlays.h"
#include "engine/core/error.h"
#include "engine/geometry/collision.h"
#include "engine/render/stand_in.h"
#include "retarget/pipeline/retargeter.h"

#include <chrono>
#include <cstdio>

namespace tactile::viewer {

struct Session::Work {
  int generation = 0;
  OpenRequest request;
  LoadedInputs in;
  std::shared_ptr<const Character> source_drawable;
  struct Target {
    std::shared_ptr<const Character> original, drawable;
    std::string label;
    std::unique_ptr<Retargeter> rt;
    std::optional<RetargetResult> result;
    std::vector<render::FrameOverlay> overlays;
    std::array<std::vector<int>, 2> feet;
    std::unique_ptr<CollisionDetector> detector; // live penetration overlay, built on first use
  };
  std::vector<Target> targets;
  ContactKinds kinds;
  std::vector<render::FrameOverlay> source_overlays;
  std::array<std::vector<int>, 2> source_feet;
  RetargetSettings settings;
};

namespace {

std::shared_ptr<const Character> drawable(const std::shared_ptr<const Character>& c) {
  if (c->has_mesh()) return c;
  auto copy = std::make_shared<Character>(*c);
  render::build_bone_tubes(*copy);
  return copy;
}

std::string seconds_text(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f s", s);
  return buf;
}

} // namespace

Session::Session(LoadFn load) : load_(std::move(load)), thread_([this] { loop(); }) {}

Session::~Session() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    queue_.clear();
    cancel_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void Session::post(Job job, bool replace_all) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (replace_all) {
      queue_.clear();
      cancel_ = true;
    } else if (job.kind == Job::Retarget) {
      std::erase_if(queue_, [](const Job& j) { return j.kind != Job::Open; });
      if (running_ && *running_ != Job::Open) cancel_ = true;
    } else if (job.kind == Job::Live) {
      std::erase_if(queue_, [](const Job& j) { return j.kind == Job::Live; });
    }
    queue_.push_back(std::move(job));
    busy_ = true;
  }
  cv_.notify_all();
}

void Session::open(const OpenRequest& request, const RetargetSettings& settings) {
  Job j;
  j.kind = Job::Open;
  j.request = request;
  j.settings = settings;
  post(std::move(j), true);
}

void Session::retarget(const RetargetSettings& settings) {
  Job j;
  j.kind = Job::Retarget;
  j.settings = settings;
  post(std::move(j), false);
}

void Session::solve_live(const RetargetSettings& settings, int frame) {
  Job j;
  j.kind = Job::Live;
  j.settings = settings;
  j.frame = frame;
  post(std::move(j), false);
}

void Session::cancel() {
  cancel_ = true;
}

std::string Session::stage() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stage_;
}

std::optional<SceneState> Session::take_scene() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::optional<SceneState> s = std::move(scene_);
  scene_.reset();
  return s;
}

std::optional<LivePatch> Session::take_live() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::optional<LivePatch> p = std::move(live_);
  live_.reset();
  return p;
}

std::vector<Message> Session::take_messages() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<Message> m = std::move(messages_);
  messages_.clear();
  return m;
}

bool Session::wait_idle(double seconds) const {
  std::unique_lock<std::mutex> lock(mutex_);
  return idle_cv_.wait_for(lock, std::chrono::duration<double>(seconds),
                           [this] { return queue_.empty() && !running_; });
}

void Session::message(Message::Kind kind, std::string text) {
  std::lock_guard<std::mutex> lock(mutex_);
  messages_.push_back({kind, std::move(text)});
}

bool Session::report(double fraction, const std::string& stage) {
  progress_ = fraction;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stage_ = stage;
  }
  return !cancel_.load();
}

void Session::loop() {
  for (;;) {
    Job job;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait(lock, [this] { return stop_ || !queue_.empty(); });
      if (stop_) return;
      job = std::move(queue_.front());
      queue_.pop_front();
      running_ = job.kind;
      cancel_ = false;
      progress_ = 0.0;
    }
    run_job(job);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      running_.reset();
      stage_.clear();
      if (queue_.empty()) busy_ = false;
    }
    idle_cv_.notify_all();
  }
}

void Session::run_job(const Job& job) {
  try {
    switch (job.kind) {
    case Job::Open:
      do_open(job);
      break;
    case Job::Retarget:
      if (!work_) throw Error("nothing is open to retarget");
      do_retarget(job.settings, false);
      break;
    case Job::Live:
      do_live(job);
      break;
    }
  } catch (const Cancelled&) {
    message(Message::Info, "cancelled");
  } catch (const std::exception& e) {
    message(Message::Error, e.what());
  }
}

void Session::do_open(const Job& job) {
  report(0.0, "loading files");
  auto w = std::make_unique<Work>();
  w->generation = work_ ? work_->generation + 1 : 1;
  w->request = job.request;
  w->in = load_(job.request);
  if (!w->in.source || !w->in.motion) throw Error("no source character or motion to show");
  if (!w->in.resolved.source.empty()) w->request = w->in.resolved;
  for (const auto& msg : w->in.warnings)
    message(Message::Warning, msg);
  w->source_drawable = drawable(w->in.source);
  const size_t n = w->in.targets.size();
  for (size_t i = 0; i < n; ++i) {
    Work::Target t;
    t.original = w->in.targets[i];
    t.drawable = drawable(t.original);
    t.label = i < w->in.target_labels.size() ? w->in.target_labels[i] : "target";
    const double lo = 0.05 + 0.45 * double(i) / double(n), hi = 0.05 + 0.45 * double(i + 1) / n;
    t.rt = std::make_unique<Retargeter>(*w->in.source, *w->in.motion, *t.original,
                                        [&](double f, const std::string& s) {
                                          return report(lo + (hi - lo) * f, t.label + ": " + s);
                                        });
    for (const auto& msg : t.rt->warnings())
      message(Message::Warning, msg);
    t.feet = foot_vertex_sets(*t.original, t.rt->target_rig().map);
    if (i == 0) {
      w->source_overlays = source_overlays(*t.rt, w->kinds);
      w->source_feet = foot_vertex_sets(*w->in.source, t.rt->source_rig().map);
    }
    w->targets.push_back(std::move(t));
  }
  work_ = std::move(w);
  do_retarget(job.settings, true);
}

void Session::do_retarget(const RetargetSettings& settings, bool new_characters) {
  Work& w = *work_;
  const size_t n = w.targets.size();
  const double base = new_characters ? 0.5 : 0.0;
  std::vector<std::optional<RetargetResult>> results(n);
  std::vector<std::vector<render::FrameOverlay>> overlays(n);
  std::string failure;
  bool cancelled = false;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    for (size_t i = 0; i < n; ++i) {
      Work::Target& t = w.targets[i];
      const double lo = base + (1 - base) * double(i) / double(n);
      const double hi = base + (1 - base) * double(i + 1) / double(n);
      results[i] = t.rt->run(settings, [&](double f, const std::string& s) {
        return report(lo + (hi - lo) * f, t.label + " " + method_name(settings.method) + ": " + s);
      });
      std::vector<std::string> warns;
      overlays[i] = target_overlays(*t.rt, *results[i], w.kinds, &warns);
      for (const auto& m : warns)
        message(Message::Warning, t.label + ": " + m);
    }
  } catch (const Cancelled&) {
    cancelled = true;
  } catch (const std::exception& e) {
    failure = e.what();
  }
  const bool ok = !cancelled && failure.empty();
  if (ok) {
    for (size_t i = 0; i < n; ++i) {
      w.targets[i].result = std::move(results[i]);
      w.targets[i].overlays = std::move(overlays[i]);
    }
    w.settings = settings;
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    message(Message::Info, std::string("retargeted ") + std::to_string(n) + " target" +
                               (n == 1 ? "" : "s") + " with " + method_name(settings.method) +
                               " in " + seconds_text(secs));
  } else if (cancelled) {
    message(Message::Info, std::string("retarget with ") + method_name(settings.method) +
                               " cancelled; the previous result is kept");
  } else {
    message(Message::Error,
            std::string("retarget with ") + method_name(settings.method) + " failed: " + failure);
  }
  // An open publishes its characters even when the first retarget did not finish.
  if (!ok && !new_characters) return;
  SceneState s;
  s.generation = w.generation;
  s.new_characters = new_characters;
  s.request = w.request;
  s.source = w.source_drawable;
  s.motion = w.in.motion;
  s.source_label = w.in.source_label;
  s.source_overlays = w.source_overlays;
  s.source_feet = w.source_feet;
  s.settings = w.settings;
  for (const Work::Target& t : w.targets) {
    TargetState ts;
    ts.label = t.label;
    ts.character = t.drawable;
    ts.original = t.original;
    ts.feet = t.feet;
    if (t.result) {
      ts.motion = std::make_shared<Motion>(t.result->motion);
      ts.overlays = t.overlays;
      ts.method = method_name(t.result->settings.method);
      ts.has_metrics = t.result->has_metrics;
      ts.metrics = t.result->metrics;
      ts.seconds = t.result->seconds;
    }
    s.targets.push_back(std::move(ts));
  }
  std::lock_guard<std::mutex> lock(mutex_);
  scene_ = std::move(s);
  live_.reset();
}

void Session::do_live(const Job& job) {
  if (!work_) return;
  Work& w = *work_;
  LivePatch p;
  p.generation = w.generation;
  p.frame = job.frame;
  for (Work::Target& t : w.targets) {
    if (!t.result || job.frame < 0 || job.frame >= int(t.result->poses.size())) {
      p.poses.emplace_back();
      p.penetrating.emplace_back();
      continue;
    }
    auto& poses = t.result->poses;
    const int f = job.frame;
    report(0.0, t.label + ": live frame " + std::to_string(f));
    CanonPose pose =
        t.rt->solve_frame(job.settings, f, f > 0 ? &poses[size_t(f - 1)] : nullptr,
                          poses[size_t(f)], std::span<const CanonPose>(poses.data(), size_t(f)));
    poses[size_t(f)] = pose;
    const CanonRig& rig = t.rt->target_rig();
    p.poses.push_back(
        motion_from_canon(t.original->skeleton, rig, {pose}, t.rt->source_motion().fps, "live"));
    std::vector<int> flagged;
    if (t.original->has_mesh()) {
      if (!t.detector) t.detector = overlay_detector(t.original->mesh, t.rt->target_rig());
      std::vector<Vec3> pos;
      canon_skin(rig, canon_fk(rig, pose), pos);
      for (const auto& tp : penetrating_pairs(*t.detector, pos)) {
        flagged.push_back(int(tp.first));
        flagged.push_back(int(tp.second));
      }
    }
    p.penetrating.push_back(std::move(flagged));
  }
  std::lock_guard<std::mutex> lock(mutex_);
  live_ = std::move(p);
}

} // namespace tactile::viewer
