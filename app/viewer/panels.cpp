// The viewer's ImGui panels: files and settings on the left, metrics on the right, the timeline
// at the bottom, and the error / drop windows over the view.
#include "app/viewer/viewer_state.h"

#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

namespace tactile::viewer {

namespace {

constexpr ImGuiWindowFlags kPanel = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize |
                                    ImGuiWindowFlags_NoCollapse |
                                    ImGuiWindowFlags_NoBringToFrontOnFocus;

void place(int x, int y, int w, int h) {
  ImGui::SetNextWindowPos(ImVec2(float(x), float(y)), ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(float(w), float(h)), ImGuiCond_Always);
}

// A docked panel without its background fill: the frame's clear already paints the panel
// colour (render_scene clears with the style's WindowBg), and under llvmpipe these
// blended, textured rectangles were most of the UI's drawing time.
void begin_panel(const char* name, ImGuiWindowFlags flags) {
  ImGui::PushStyleColor(ImGuiCol_WindowBg, ImVec4(0, 0, 0, 0));
  ImGui::Begin(name, nullptr, flags);
  ImGui::PopStyleColor();
}

// A double slider; log = logarithmic. Returns true when the value changed.
bool slider(const char* label, double& v, double lo, double hi, bool log,
            const char* fmt = "%.3g") {
  return ImGui::SliderScalar(label, ImGuiDataType_Double, &v, &lo, &hi, fmt,
                             log ? ImGuiSliderFlags_Logarithmic : ImGuiSliderFlags_None);
}

void help(const char* text) {
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", text);
}

void files_section(ViewerState& s) {
  if (!ImGui::CollapsingHeader("Files", ImGuiTreeNodeFlags_DefaultOpen)) return;
  ImGui::PushItemWidth(-70);
  ImGui::InputText("source", &s.source_path);
  help("character with the motion (.glb/.gltf/.bvh); empty = bundled defaults");
  ImGui::InputText("motion", &s.motion_path);
  help("optional motion file on the source's skeleton");
  ImGui::InputText("clip", &s.clip);
  ImGui::InputText("targets", &s.targets_text);
  help("comma-separated target characters");
  ImGui::InputFloat("BVH scale", &s.bvh_scale, 0, 0, "%.4g");
  help("metres per file unit of the BVH files opened (0 = automatic, from the figure's "
       "height); view --bvh-scale sets it");
  ImGui::PopItemWidth();
  if (ImGui::Button("Open")) s.open_from_fields();
  ImGui::SameLine();
  ImGui::TextDisabled("(or drop files on the window)");
  if (!s.prefs.recent.empty() && ImGui::TreeNode("Recent files")) {
    for (const auto& r : s.prefs.recent)
      if (ImGui::Selectable(r.c_str())) s.dropped = {r};
    ImGui::TreePop();
  }
}

void method_section(ViewerState& s) {
  if (!ImGui::CollapsingHeader("Retarget", ImGuiTreeNodeFlags_DefaultOpen)) return;
  RetargetSettings& st = s.settings;
  bool changed = false;
  // The methods the settings parser accepts (a failing one shows the Retargeter's error).
  static const std::vector<Method> methods = [] {
    std::vector<Method> out;
    for (Method m : {Method::Copy, Method::CopyIk, Method::Optimize, Method::Network,
                     Method::NetworkEso, Method::NetworkIk}) {
      try {
        if (parse_method(method_name(m)) == m) out.push_back(m);
      } catch (const std::exception&) {
      }
    }
    return out;
  }();
  ImGui::PushItemWidth(-90);
  if (ImGui::BeginCombo("method", method_name(st.method))) {
    for (Method m : methods)
      if (ImGui::Selectable(method_name(m), m == st.method)) {
        st.method = m;
        changed = true;
      }
    ImGui::EndCombo();
  }
  if (ImGui::Button("Defaults")) {
    st = with_default_tuning(st);
    changed = true;
  }
  help("the shipped energy weights and solver settings (the viewer remembers the last ones, "
       "also those given with --set); the method and the weights file stay");
  ImGui::TextDisabled("energy weights");
  changed |= slider("lambda", st.weights.lambda, 0.0, 10000.0, true);
  help("self-contact term E_j2j");
  changed |= slider("beta", st.weights.beta, 0.0, 10000.0, true);
  help("interpenetration term E_int");
  changed |= slider("gamma", st.weights.gamma, 0.0, 10000.0, true);
  help("foot-contact term E_foot");
  changed |= ImGui::Checkbox("planted feet anchored", &st.weights.foot_anchor);
  help("E_foot measures a planted foot's displacement from where it was planted (off: from the "
       "previous frame, the paper's Eq. 6)");
  changed |= slider("omega", st.weights.omega, 0.0, 10000.0, true);
  help("end-effector velocity term E_ee");
  changed |= slider("rho", st.weights.rho, 0.0, 10000.0, true);
  help("joint rotations inside E_weak");
  changed |= slider("torso weight", st.weights.torso_weight, 0.0, 100.0, true);
  help("E_weak's rotation weight on the spine, neck and head, times rho (the paper's: "
       "1)");
  changed |= slider("root pull", st.weights.root_pull, 0.0, 1.0, false, "%.2f");
  help("E_weak's root velocity target pulled back to the copy's root path (0 = the paper's)");
  changed |= slider("root weight", st.weights.root_weight, 0.0, 10000.0, true);
  help("weight of E_weak's root term (the paper's: 1)");
  changed |= slider("sigma", st.weights.sigma, 0.01, 5.0, true);
  help("cone distance field parameter of E_int");
  changed |= ImGui::Checkbox("geodesic weighting", &st.weights.geodesic);
  if (st.weights.geodesic)
    changed |= slider("strength", st.weights.geodesic_strength, 0.0, 1.0, false, "%.2f");
  ImGui::TextDisabled(st.method == Method::NetworkEso ? "ESO" : "optimiser");
  changed |=
      ImGui::SliderInt("iterations", &st.iterations, 1, 300, "%d", ImGuiSliderFlags_Logarithmic);
  {
    // 0 = the method's default (step_of): the slider shows the step the run uses.
    double step = step_of(st);
    if (slider("step", step, 1e-4, 1.0, true, "%.4g")) {
      st.step = step;
      changed = true;
    }
    double root_step = root_step_of(st);
    if (slider("root step", root_step, 1e-4, 1.0, true, "%.4g")) {
      st.root_step = root_step;
      changed = true;
    }
    help("the root velocity's step as a fraction of the step");
    int redetect = redetect_of(st);
    if (ImGui::SliderInt("re-detect", &redetect, 1, 100, "every %d",
                         ImGuiSliderFlags_Logarithmic)) {
      st.redetect = std::max(1, redetect);
      changed = true;
    }
    help("E_int's colliding pairs re-detected every N iterations / ESO steps");
  }
  if (st.method == Method::Network || st.method == Method::NetworkEso ||
      st.method == Method::NetworkIk) {
    ImGui::InputText("weights", &st.network_weights);
    help("trained network weights (empty = the bundled default)");
    changed |= ImGui::IsItemDeactivatedAfterEdit();
  }
  ImGui::PopItemWidth();
  if (changed) s.settings_changed();

  const bool busy = s.session->busy();
  if (ImGui::Button(busy ? "Retarget (queued)" : "Retarget")) s.retarget();
  ImGui::SameLine();
  if (ImGui::Checkbox("live", &s.live) && s.live) s.settings_changed();
  help("re-solve the shown frame on every slider change");
  if (busy) {
    ImGui::ProgressBar(float(s.session->progress()), ImVec2(-70, 0));
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) s.session->cancel();
    ImGui::TextWrapped("%s", s.session->stage().c_str());
  }
}

void overlay_section(ViewerState& s) {
  if (!ImGui::CollapsingHeader("View", ImGuiTreeNodeFlags_DefaultOpen)) return;
  render::OverlayFlags& o = s.prefs.overlays;
  bool changed = false;
  changed |= ImGui::Checkbox("contacts", &o.contacts);
  ImGui::SameLine();
  changed |= ImGui::Checkbox("penetrations", &o.penetrations);
  changed |= ImGui::Checkbox("feet", &o.feet);
  ImGui::SameLine();
  changed |= ImGui::Checkbox("skeleton", &o.skeleton);
  ImGui::SameLine();
  changed |= ImGui::Checkbox("labels", &o.labels);
  if (changed) s.overlays_changed();
  const std::pair<const char*, render::CameraPreset> presets[] = {
      {"Front", render::CameraPreset::Front},
      {"Side", render::CameraPreset::Side},
      {"Back", render::CameraPreset::Back},
      {"Top", render::CameraPreset::Top}};
  for (const auto& [name, p] : presets) {
    if (ImGui::Button(name)) {
      s.camera.preset(p);
      s.frame_all();
    }
    ImGui::SameLine();
  }
  if (ImGui::Button("Frame all")) s.frame_all();
  help(
      "F; presets 1 front, 2 back, 3 side, 7 top; drag to orbit, right-drag to pan, wheel to zoom");
  bool follow = s.prefs.follow; // its own line: the preset row fills the panel
  if (ImGui::Checkbox("follow the characters", &follow)) s.set_follow(follow);
  help("the camera moves with the characters, framed on one instant instead of their whole "
       "path (clips that travel)");
}

void output_section(ViewerState& s) {
  if (!ImGui::CollapsingHeader("Export", ImGuiTreeNodeFlags_DefaultOpen)) return;
  ImGui::PushItemWidth(-90);
  if (s.scene && !s.scene->targets.empty()) {
    const auto& ts = s.scene->targets;
    s.export_target = std::clamp(s.export_target, 0, int(ts.size()) - 1);
    if (ImGui::BeginCombo("result", ts[size_t(s.export_target)].label.c_str())) {
      for (int i = 0; i < int(ts.size()); ++i)
        if (ImGui::Selectable(ts[size_t(i)].label.c_str(), i == s.export_target))
          s.export_target = i;
      ImGui::EndCombo();
    }
  }
  ImGui::InputText("file", &s.export_path);
  help(".glb (the target with the result) or .bvh");
  ImGui::PopItemWidth();
  ImGui::SameLine();
  if (ImGui::Button("Export")) s.export_result();
  ImGui::PushItemWidth(-90);
  ImGui::InputText("png", &s.screenshot_path);
  ImGui::PopItemWidth();
  ImGui::SameLine();
  if (ImGui::Button("Screenshot")) s.pending_screenshot = s.screenshot_path;
}

void left_panel(ViewerState& s) {
  place(0, 0, s.left_px, s.fb_height);
  begin_panel("Tactile", kPanel);
  files_section(s);
  method_section(s);
  overlay_section(s);
  output_section(s);
  ImGui::End();
}

// A per-frame plot with the current frame marked by a vertical line.
void plot(const char* label, const std::vector<double>& values, int frame, ImU32 color) {
  std::vector<float> v(values.size());
  float hi = 0;
  for (size_t i = 0; i < values.size(); ++i) {
    v[i] = std::isfinite(values[i]) ? float(values[i]) : 0.0f;
    hi = std::max(hi, v[i]);
  }
  char overlay[64];
  const double cur = frame >= 0 && frame < int(values.size()) ? values[size_t(frame)] : NAN;
  if (std::isfinite(cur))
    std::snprintf(overlay, sizeof overlay, "%s %.4g", label, cur);
  else // e.g. the contact error of a frame without contacts (plotted as 0)
    std::snprintf(overlay, sizeof overlay, "%s - (none this frame)", label);
  ImGui::PushStyleColor(ImGuiCol_PlotLines, color);
  ImGui::PlotLines("##plot", v.data(), int(v.size()), 0, overlay, 0.0f, hi > 0 ? hi * 1.1f : 1.0f,
                   ImVec2(ImGui::GetContentRegionAvail().x, 56)); // 1.86: -1 is not "fill" here
  ImGui::PopStyleColor();
  if (v.size() > 1 && frame >= 0) {
    ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
    const float x = a.x + (b.x - a.x) * float(frame) / float(v.size() - 1);
    ImGui::GetWindowDrawList()->AddLine(ImVec2(x, a.y), ImVec2(x, b.y), IM_COL32(20, 20, 20, 220),
                                        1.5f);
  }
}

void right_panel(ViewerState& s) {
  place(s.fb_width - s.right_px, 0, s.right_px, s.fb_height - s.bottom_px);
  begin_panel("Metrics", kPanel);
  if (!s.scene) {
    ImGui::TextDisabled(s.session->busy() ? "loading..." : "nothing open");
    ImGui::End();
    return;
  }
  const auto& ts = s.scene->targets;
  const int shown = std::min<int>(3, int(ts.size()));
  if (ImGui::BeginTable("metrics", 1 + shown, ImGuiTableFlags_Borders | ImGuiTableFlags_RowBg)) {
    ImGui::TableSetupColumn("");
    for (int i = 0; i < shown; ++i)
      ImGui::TableSetupColumn(ts[size_t(i)].label.c_str());
    ImGui::TableHeadersRow();
    auto row = [&](const char* name, auto value) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(name);
      for (int i = 0; i < shown; ++i) {
        const TargetState& t = ts[size_t(i)];
        ImGui::TableNextColumn();
        if (!t.has_metrics)
          ImGui::TextDisabled("-");
        else
          ImGui::Text("%s", value(t).c_str());
      }
    };
    auto num = [](double v, const char* f) {
      if (std::isnan(v)) return std::string("n/a");
      char b[32];
      std::snprintf(b, sizeof b, f, v);
      return std::string(b);
    };
    row("method", [](const TargetState& t) { return t.method; });
    row("penetration", [&](const TargetState& t) { return num(t.metrics.penetration, "%.4f"); });
    row("contact err", [&](const TargetState& t) { return num(t.metrics.contact_error, "%.4f"); });
    row("foot acc", [&](const TargetState& t) { return num(t.metrics.foot_accuracy, "%.3f"); });
    row("position err",
        [&](const TargetState& t) { return num(t.metrics.position_error, "%.3g"); });
    row("pen. rate", [&](const TargetState& t) { return num(t.metrics.penetration_rate, "%.4f"); });
    row("seconds", [&](const TargetState& t) { return num(t.seconds, "%.1f"); });
    ImGui::EndTable();
  }
  if (ts.size() > 3) ImGui::TextDisabled("(first 3 targets in the table)");
  ImGui::Separator();
  const int frame = s.playback.frame();
  for (const auto& t : ts) {
    if (!t.has_metrics) continue;
    ImGui::PushID(&t);
    ImGui::TextUnformatted((t.label + " / " + t.method).c_str());
    plot("penetration", t.metrics.penetration_per_frame, frame, IM_COL32(210, 40, 40, 255));
    plot("contact err", t.metrics.contact_error_per_frame, frame, IM_COL32(40, 90, 200, 255));
    ImGui::PopID();
  }
  if (s.live) ImGui::TextWrapped("live: metrics are those of the last full retarget");
  ImGui::End();
}

void timeline(ViewerState& s) {
  place(s.left_px, s.fb_height - s.bottom_px, s.fb_width - s.left_px, s.bottom_px);
  begin_panel("Timeline", kPanel | ImGuiWindowFlags_NoTitleBar);
  Playback& p = s.playback;
  if (ImGui::Button("|<")) p.set_frame(0);
  ImGui::SameLine();
  if (ImGui::Button("<")) p.step(-1);
  ImGui::SameLine();
  if (ImGui::Button(p.playing() ? "Pause" : "Play ")) p.toggle();
  ImGui::SameLine();
  if (ImGui::Button(">")) p.step(1);
  ImGui::SameLine();
  if (ImGui::Button(">|")) p.set_frame(p.frames() - 1);
  ImGui::SameLine();
  ImGui::Checkbox("loop", &p.loop);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(140);
  ImGui::SliderFloat("speed", &p.speed, 0.05f, 4.0f, "%.2fx", ImGuiSliderFlags_Logarithmic);
  ImGui::SameLine();
  ImGui::Text("%.2f / %.2f s   %.1f ms/frame", p.time(), p.duration(), s.frame_ms);
  int f = p.frame();
  ImGui::SetNextItemWidth(-1);
  if (ImGui::SliderInt("##frame", &f, 0, p.frames() - 1, "frame %d")) {
    p.set_playing(false);
    p.set_frame(f);
  }
  if (!s.warnings.empty()) {
    // Before the newest message: a later message would otherwise hide the file warnings.
    ImGui::TextColored(ImVec4(0.6f, 0.4f, 0.0f, 1), "[%zu warning%s]", s.warnings.size(),
                       s.warnings.size() == 1 ? "" : "s");
    if (ImGui::IsItemHovered()) {
      ImGui::BeginTooltip();
      for (const std::string& w : s.warnings)
        ImGui::TextUnformatted(w.c_str());
      ImGui::EndTooltip();
    }
    if (!s.log.empty()) ImGui::SameLine();
  }
  if (!s.log.empty()) {
    const Message& m = s.log.back();
    const ImVec4 col = m.kind == Message::Error     ? ImVec4(0.8f, 0.1f, 0.1f, 1)
                       : m.kind == Message::Warning ? ImVec4(0.6f, 0.4f, 0.0f, 1)
                                                    : ImVec4(0.2f, 0.2f, 0.2f, 1);
    ImGui::TextColored(col, "%s", m.text.c_str());
  }
  ImGui::End();
}

void error_window(ViewerState& s) {
  if (s.errors.empty()) return;
  const float w = std::min(560.0f, float(s.view_w) - 20.0f);
  ImGui::SetNextWindowPos(ImVec2(float(s.view_x) + (float(s.view_w) - w) * 0.5f, 40.0f),
                          ImGuiCond_Always);
  ImGui::SetNextWindowSize(ImVec2(w, 0), ImGuiCond_Always);
  ImGui::PushStyleColor(ImGuiCol_WindowBg, ImVec4(1.0f, 0.93f, 0.93f, 0.97f));
  ImGui::Begin("Error", nullptr, ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoMove);
  const size_t first = s.errors.size() > 4 ? s.errors.size() - 4 : 0;
  for (size_t i = first; i < s.errors.size(); ++i)
    ImGui::TextColored(ImVec4(0.7f, 0.05f, 0.05f, 1), "%s", s.errors[i].c_str());
  if (ImGui::Button("Dismiss")) s.errors.clear();
  ImGui::End();
  ImGui::PopStyleColor();
}

// A dropped (or recent) file: ask what it is.
void drop_window(ViewerState& s) {
  if (s.dropped.empty()) return;
  ImGui::SetNextWindowPos(ImVec2(float(s.view_x) + float(s.view_w) * 0.5f, float(s.view_h) * 0.5f),
                          ImGuiCond_Always, ImVec2(0.5f, 0.5f));
  ImGui::Begin("Open file", nullptr,
               ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoCollapse);
  for (const auto& f : s.dropped)
    ImGui::TextUnformatted(f.c_str());
  std::optional<DropRole> role;
  if (ImGui::Button("Source (with its clip)")) role = DropRole::Source;
  ImGui::SameLine();
  if (ImGui::Button("Motion")) role = DropRole::Motion;
  if (ImGui::Button("Add target")) role = DropRole::AddTargets;
  ImGui::SameLine();
  if (ImGui::Button("Replace targets")) role = DropRole::ReplaceTargets;
  ImGui::SameLine();
  if (ImGui::Button("Cancel")) s.dropped.clear();
  if (role) s.open_dropped(*role);
  ImGui::End();
}

} // namespace

void draw_panels(ViewerState& s) {
  if (!s.panels_hidden) {
    left_panel(s);
    right_panel(s);
    timeline(s);
  }
  error_window(s);
  drop_window(s);
}

} // namespace tactile::viewer
