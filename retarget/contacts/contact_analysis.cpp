#include "retarget/contacts/contact_analysis.h"

#include "engine/core/error.h"

namespace tactile {

int ContactAnalysis::frames_with_contacts() const {
  int n = 0;
  for (const auto& f : self)
    n += f.empty() ? 0 : 1;
  return n;
}

std::string contact_name(const SelfContact& c) {
  return group_name(c.hand) + "-" + group_name(c.other);
}

std::map<std::string, int> ContactAnalysis::part_frames() const {
  std::map<std::string, int> out;
  for (const auto& f : self)
    for (const auto& c : f)
      ++out[contact_name(c)];
  return out;
}

ContactAnalysis analyze_contacts(const Character& source, const CanonRig& rig, const Motion& m,
                                 const ContactSettings& settings, const ProgressFn& progress) {
  if (!source.has_mesh()) throw Error(source.source_path, "source needs a mesh");
  // Self-contacts take the bulk of the time: report 0..0.95 from them.
  ProgressFn inner;
  if (progress)
    inner = [&](double f, const std::string& stage) { return progress(0.95 * f, stage); };
  auto self = detect_self_contacts(source, rig, m, settings.self, inner);
  report_progress(progress, 0.95, "foot contacts");
  ContactAnalysis a = analyze_foot_contacts(source, rig, m, settings);
  a.self = std::move(self);
  report_progress(progress, 1.0, "foot contacts");
  return a;
}

ContactAnalysis analyze_foot_contacts(const Character& source, const CanonRig& rig, const Motion& m,
                                      const ContactSettings& settings) {
  ContactAnalysis a;
  a.fps = m.fps;
  a.settings = settings;
  a.height = rig.height > 0 ? rig.height : source.height();
  a.self.assign(size_t(m.frames), {});
  a.feet = detect_foot_contacts(source.skeleton, rig, m, settings.feet);
  return a;
}

nlohmann::json contacts_to_json(const ContactAnalysis& a, const std::string& source_path,
                                const std::string& clip, const std::vector<uint32_t>* corr,
                                const std::string& target_path, int target_vertices) {
  using nlohmann::json;
  const auto& ss = a.settings.self;
  const float scale = a.height / ss.reference_height;
  json j;
  j["source"] = source_path;
  j["clip"] = clip;
  j["fps"] = a.fps;
  j["frames"] = a.frames();
  j["height"] = a.height;
  j["settings"] = {
      {"touch_distance", ss.touch_distance * scale},
      {"proximity_distance", ss.proximity_distance * scale},
      {"cosine_threshold", ss.cosine_threshold},
      {"rest_speed", ss.rest_speed * scale},
      {"pairs_per_contact", ss.pairs_per_contact},
      {"gap_measure",
       ss.gap_measure == SelfContactSettings::GapMeasure::Surface ? "surface" : "vertices"},
      {"exclude_own_forearm", ss.exclude_own_forearm},
      {"foot_toe_height", a.settings.feet.toe_height * a.height / a.settings.feet.reference_height},
      {"foot_displacement",
       a.settings.feet.displacement * a.height / a.settings.feet.reference_height},
      {"foot_reference_fps", a.settings.feet.reference_fps},
      {"foot_window", a.settings.feet.window},
      {"foot_window_frames", fill_window_frames(a.settings.feet, a.fps)}};
  j["frames_with_contacts"] = a.frames_with_contacts();
  json parts = json::object();
  for (const auto& [name, n] : a.part_frames())
    parts[name] = n;
  j["parts"] = parts;
  j["target"] = corr && !target_path.empty() ? json(target_path) : json(nullptr);
  j["target_vertices"] = corr ? json(target_vertices) : json(nullptr);
  json frames = json::array();
  for (int f = 0; f < a.frames(); ++f) {
    json jf;
    jf["frame"] = f;
    json cs = json::array();
    for (const auto& c : a.self[f]) {
      json jc;
      jc["hand"] = group_name(c.hand);
      jc["other"] = group_name(c.other);
      jc["intersecting"] = c.intersecting;
      jc["gap"] = c.gap;
      jc["vertex_gap"] = c.vertex_gap;
      jc["cosine"] = c.cosine;
      json pairs = json::array();
      for (const auto& p : c.pairs)
        pairs.push_back({p.hand, p.other, p.distance});
      jc["pairs"] = pairs;
      if (corr) {
        json tp = json::array();
        for (const auto& t : transfer_pairs(c, *corr))
          tp.push_back({t.a, t.b});
        jc["target_pairs"] = tp;
      }
      cs.push_back(jc);
    }
    jf["contacts"] = cs;
    json feet = json::object();
    for (int k = 0; k < kFootJoints; ++k)
      feet[foot_joint_name(k)] = f < a.feet.frames() && a.feet.flags[f][k] != 0;
    jf["feet"] = feet;
    frames.push_back(jf);
  }
  j["per_frame"] = frames;
  return j;
}

} // namespace tactile
