#include "app/info_report.h"

#include "engine/core/files.h"
#include "engine/io/io.h"

#include <cmath>
#include <cstdio>
#include <functional>
#include <sstream>

namespace tactile::app {

using nlohmann::json;

namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

json mesh_json(const Character& c) {
  if (!c.has_mesh()) return nullptr;
  const Mesh& m = c.mesh;
  json parts = json::array();
  std::vector<int> per_part(std::max<size_t>(m.part_names.size(), 1), 0);
  for (int p : m.part)
    if (p >= 0 && p < int(per_part.size())) ++per_part[p];
  for (size_t i = 0; i < m.part_names.size(); ++i)
    parts.push_back({{"name", m.part_names[i]}, {"vertices", per_part[i]}});
  int max_influences = 0, unskinned = 0;
  for (int v = 0; v < m.vertex_count(); ++v) {
    if (size_t(v) >= c.skin.weights.size()) {
      ++unskinned;
      continue;
    }
    int k = 0;
    float sum = 0;
    for (float w : c.skin.weights[v]) {
      k += w > 0;
      sum += w;
    }
    max_influences = std::max(max_influences, k);
    unskinned += !(sum > 0);
  }
  return {{"vertices", m.vertex_count()},
          {"triangles", m.triangle_count()},
          {"parts", parts},
          {"max_influences", max_influences},
          {"unskinned_vertices", unskinned}};
}

} // namespace

json info_json(const Asset& asset, const HumanoidMap& map) {
  const Character& c = asset.character;
  const Skeleton& s = c.skeleton;
  const std::string ext = extension_of(c.source_path);
  json j;
  j["file"] = c.source_path;
  j["format"] = ext == ".bvh" ? "BVH" : "glTF";
  j["name"] = c.name;
  j["height_m"] = c.height();

  const auto inv = map.inverse(s.size());
  json tree = json::array();
  for (int i = 0; i < s.size(); ++i)
    tree.push_back({{"name", s.names[i]},
                    {"parent", s.parents[i]},
                    {"canonical", inv[i] >= 0 ? json(kCanonName[inv[i]]) : json(nullptr)}});
  j["skeleton"] = {{"joints", s.size()}, {"tree", tree}};

  json mapping = json::object();
  for (int k = 0; k < kCanonCount; ++k)
    mapping[kCanonName[k]] = map.joint[k] >= 0 ? json(s.names[map.joint[k]]) : json(nullptr);
  const auto missing = map.missing_required();
  j["humanoid"] = {
      {"usable", missing.empty()}, {"missing", missing}, {"map", mapping}, {"notes", map.notes}};

  const BindPose bp = classify_bind_pose(s, map);
  j["bind_pose"] = {{"kind", to_string(bp.kind)}, {"description", bp.describe()}};
  if (bp.kind != BindPoseKind::Unknown) {
    j["bind_pose"]["left_arm_elevation_deg"] = bp.left_deg;
    j["bind_pose"]["right_arm_elevation_deg"] = bp.right_deg;
  }

  // Which way the rest pose faces (left x up): +Z is glTF's forward; render's front view and
  // make-motion turn to any other.
  if (map.has(Canon::LeftUpLeg) && map.has(Canon::RightUpLeg) && map.has(Canon::LeftArm) &&
      map.has(Canon::RightArm)) {
    const double deg = facing_yaw(s, map) * 180.0 / M_PI;
    std::string d = fmt("%.0f degrees from +Z", deg);
    const std::pair<double, const char*> axes[] = {
        {0, "+Z"}, {90, "+X"}, {180, "-Z"}, {-180, "-Z"}, {-90, "-X"}};
    for (const auto& [a, name] : axes)
      if (std::abs(deg - a) < 2.0) d = name;
    j["facing"] = {{"yaw_deg", deg}, {"description", d}};
  }

  j["mesh"] = mesh_json(c);
  json clips = json::array();
  for (const auto& m : asset.clips)
    clips.push_back(
        {{"name", m.name}, {"frames", m.frames}, {"fps", m.fps}, {"duration_s", m.duration()}});
  j["clips"] = clips;
  j["warnings"] = asset.warnings;
  return j;
}

std::string info_text(const json& j) {
  std::ostringstream o;
  o << "file       " << j["file"].get<std::string>() << " (" << j["format"].get<std::string>()
    << ")\n";
  if (!j["name"].get<std::string>().empty())
    o << "name       " << j["name"].get<std::string>() << "\n";
  o << "height     " << fmt("%.3f", j["height_m"].get<double>()) << " m\n";
  const json& bp = j["bind_pose"];
  o << "bind pose  " << bp["description"].get<std::string>();
  if (bp.contains("left_arm_elevation_deg"))
    o << " (upper arms " << fmt("%+.1f", bp["left_arm_elevation_deg"].get<double>()) << " / "
      << fmt("%+.1f", bp["right_arm_elevation_deg"].get<double>())
      << " degrees above horizontal, left / right)";
  o << "\n";
  if (j.contains("facing"))
    o << "facing     " << j["facing"]["description"].get<std::string>() << "\n";
  if (j["mesh"].is_null()) {
    o << "mesh       none\n";
  } else {
    const json& m = j["mesh"];
    o << "mesh       " << m["vertices"].get<int>() << " vertices, " << m["triangles"].get<int>()
      << " triangles, " << m["parts"].size() << " part(s)";
    std::string sep = ": ";
    for (const auto& p : m["parts"]) {
      o << sep << p["name"].get<std::string>() << " (" << p["vertices"].get<int>() << ")";
      sep = ", ";
    }
    o << "\nskin       max " << m["max_influences"].get<int>() << " influences per vertex, "
      << m["unskinned_vertices"].get<int>() << " unskinned vertices\n";
  }
  o << "clips      " << j["clips"].size() << "\n";
  int idx = 0;
  for (const auto& c : j["clips"])
    o << "  " << idx++ << ": '" << c["name"].get<std::string>() << "' " << c["frames"].get<int>()
      << " frames @ " << fmt("%g", c["fps"].get<double>()) << " fps, "
      << fmt("%.2f", c["duration_s"].get<double>()) << " s\n";

  const json& h = j["humanoid"];
  int mapped = 0;
  for (const auto& el : h["map"].items())
    mapped += !el.value().is_null();
  o << "humanoid   " << (h["usable"].get<bool>() ? "usable" : "NOT usable") << ", " << mapped
    << " of " << kCanonCount << " canonical joints mapped";
  if (!h["missing"].empty()) {
    o << "; missing";
    for (const auto& m : h["missing"])
      o << " " << m.get<std::string>();
  }
  o << "\n";

  const json& tree = j["skeleton"]["tree"];
  o << "skeleton   " << tree.size() << " joints ([Canonical] = humanoid map)\n";
  std::vector<std::vector<int>> kids(tree.size());
  std::vector<int> roots;
  for (size_t i = 0; i < tree.size(); ++i) {
    const int p = tree[i]["parent"].get<int>();
    if (p >= 0)
      kids[p].push_back(int(i));
    else
      roots.push_back(int(i));
  }
  std::function<void(int, int)> walk = [&](int i, int depth) {
    o << "  " << std::string(size_t(depth) * 2, ' ') << tree[i]["name"].get<std::string>();
    if (!tree[i]["canonical"].is_null())
      o << "  [" << tree[i]["canonical"].get<std::string>() << "]";
    o << "\n";
    for (int c : kids[i])
      walk(c, depth + 1);
  };
  for (int r : roots)
    walk(r, 0);

  if (!j["warnings"].empty()) {
    o << "warnings\n";
    for (const auto& w : j["warnings"])
      o << "  " << w.get<std::string>() << "\n";
  }
  o << "map notes\n";
  for (const auto& n : h["notes"])
    o << "  " << n.get<std::string>() << "\n";
  return o.str();
}

json info_for_file(const std::string& path, float bvh_scale, const std::string& map_json) {
  LoadOptions opt;
  opt.bvh_scale = bvh_scale;
  Asset asset = load_asset(path, opt);
  asset.character.map_override = map_json;
  return info_json(asset, map_character_partial(asset.character));
}

} // namespace tactile::app
