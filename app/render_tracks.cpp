#include "app/render_tracks.h"

#include "app/viewer/result_overlays.h"

#include "engine/core/error.h"
#include "engine/humanoid/humanoid.h"
#include "engine/render/colors.h"
#include "engine/render/stand_in.h"
#include "retarget/contacts/foot_contacts.h"
#include "retarget/pipeline/retargeter.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace tactile::app {

namespace {

std::shared_ptr<const Character> drawable(std::shared_ptr<const Character> c) {
  if (c->has_mesh()) return c;
  auto copy = std::make_shared<Character>(*c);
  render::build_bone_tubes(*copy);
  return copy;
}

} // namespace

std::vector<std::string> render_method_names() {
  std::vector<std::string> out = {"rest"};
  for (Method m : {Method::Copy, Method::CopyIk, Method::Optimize, Method::Network,
                   Method::NetworkEso, Method::NetworkIk})
    out.push_back(method_name(m));
  return out;
}

void check_render_method(const std::string& name) {
  auto known = render_method_names();
  if (std::find(known.begin(), known.end(), name) != known.end()) return;
  std::string list;
  for (const auto& k : known)
    list += (list.empty() ? "" : ", ") + k;
  throw Error("unknown method '" + name + "' (known: " + list + ")");
}

BuiltTracks build_tracks(std::shared_ptr<const Character> source,
                         std::shared_ptr<const Motion> motion, const std::string& source_label,
                         const std::vector<RenderTarget>& targets,
                         const std::vector<std::string>& methods, const RetargetSettings& settings,
                         int max_frames, const ProgressFn& progress) {
  for (const auto& m : methods)
    check_render_method(m);
  if (!source || !motion) throw Error("render: no source character or motion");
  BuiltTracks out;
  auto add_warning = [&out](const std::string& w) {
    if (std::find(out.warnings.begin(), out.warnings.end(), w) == out.warnings.end())
      out.warnings.push_back(w);
  };
  const int retarget_methods = int(std::count_if(methods.begin(), methods.end(),
                                                 [](const std::string& m) { return m != "rest"; }));
  const int jobs = std::max(1, int(targets.size()) * retarget_methods);
  int job = 0;

  render::Track src;
  src.character = drawable(source);
  src.motion = motion;
  src.label = source_label;
  src.color_index = 0;
  out.tracks.push_back(src); // overlays filled from the first Retargeter (they are the same)
  out.front_yaw = facing_yaw(source->skeleton, map_character_partial(*source));
  bool source_overlays = false;
  // Contact ids: one per (hand, other part) kind, in order of first appearance.
  viewer::ContactKinds kinds;

  RunOptions run;
  if (max_frames > 0) run.last = std::min(max_frames, motion->frames);
  for (size_t ti = 0; ti < targets.size(); ++ti) {
    const RenderTarget& tg = targets[ti];
    std::unique_ptr<Retargeter> rt;
    for (const std::string& method : methods) {
      render::Track tr;
      tr.character = drawable(tg.character);
      tr.color_index = 1 + int(ti);
      tr.label = tg.label + " / " + method;
      if (method == "rest") {
        out.tracks.push_back(tr);
        continue;
      }
      const double base = double(job) / jobs;
      auto sub = [&](double lo, double hi) -> ProgressFn {
        return [&, lo, hi](double f, const std::string& stage) {
          return !progress || progress(base + (lo + (hi - lo) * f) / jobs,
                                       tg.label + " " + method + ": " + stage);
        };
      };
      if (!rt) rt = std::make_unique<Retargeter>(*source, *motion, *tg.character, sub(0.0, 0.3));
      RetargetSettings s = settings;
      s.method = parse_method(method);
      RetargetResult r = rt->run(s, sub(0.3, 1.0), run);
      ++job;
      // The Retargeter's own warnings (about the inputs) once per target, not per method.
      const auto& inputs = rt->warnings();
      for (const auto& w : r.warnings) {
        const bool input = std::find(inputs.begin(), inputs.end(), w) != inputs.end();
        add_warning(tg.label + (input ? "" : " / " + method) + ": " + w);
      }

      if (!source_overlays) {
        // Source overlays: self-contact pairs and foot contacts, per source frame.
        render::Track& st = out.tracks[0];
        st.foot_vertices = viewer::foot_vertex_sets(*source, rt->source_rig().map);
        st.overlays = viewer::source_overlays(*rt, kinds);
        source_overlays = true;
      }
      // Target overlays per result frame: transferred pairs (same ids), penetrations, feet.
      tr.motion = std::make_shared<Motion>(r.motion);
      tr.foot_vertices = viewer::foot_vertex_sets(*tg.character, rt->target_rig().map);
      std::vector<std::string> overlay_warnings;
      tr.overlays = viewer::target_overlays(*rt, r, kinds, &overlay_warnings);
      for (const auto& w : overlay_warnings)
        add_warning(tg.label + ": " + w);
      MethodResult mr;
      mr.target = tg.label;
      mr.method = method;
      mr.has_metrics = r.has_metrics;
      mr.metrics = r.metrics;
      mr.seconds = r.seconds;
      if (r.has_metrics) tr.notes = viewer::metric_lines(r.metrics);
      out.results.push_back(mr);
      out.tracks.push_back(tr);
    }
  }
  return out;
}

std::string metrics_table(const std::vector<MethodResult>& results) {
  if (results.empty()) return {};
  std::string t;
  char line[256];
  std::snprintf(line, sizeof line, "%-22s %-12s %11s %13s %9s %12s %9s %8s\n", "target", "method",
                "penetration", "contact_err", "foot_acc", "position_err", "pen_rate", "seconds");
  t += line;
  for (const auto& r : results) {
    if (!r.has_metrics) {
      std::snprintf(line, sizeof line, "%-22s %-12s %s\n", r.target.c_str(), r.method.c_str(),
                    "(no metrics: they need the whole clip, drop --frames)");
    } else {
      const Metrics& m = r.metrics;
      // No contact frame: no contact error ("-", as `tactile metrics` and `eval` print it).
      char contact[32] = "-";
      if (std::isfinite(m.contact_error))
        std::snprintf(contact, sizeof contact, "%.5f", m.contact_error);
      std::snprintf(line, sizeof line, "%-22s %-12s %11.5f %13s %9.3f %12.4g %9.4f %8.1f\n",
                    r.target.c_str(), r.method.c_str(), m.penetration, contact, m.foot_accuracy,
                    m.position_error, m.penetration_rate, r.seconds);
    }
    t += line;
  }
  return t;
}

} // namespace tactile::app
