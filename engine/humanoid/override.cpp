// map_humanoid: the automatic map, then the JSON override, then the usability check.
#include "engine/core/error.h"
#include "engine/core/files.h"
#include "engine/humanoid/humanoid.h"
#include "engine/humanoid/names.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <map>
#include <utility>
#include <vector>

namespace tactile {
namespace {
std::string quoted(const std::string& s) {
  std::string r(1, '\'');
  r += s;
  r += '\'';
  return r;
}
} // namespace

int canon_index(const std::string& name) {
  for (int c = 0; c < kCanonCount; ++c)
    if (name == kCanonName[c]) return c;
  return -1;
}

void apply_humanoid_override(HumanoidMap& m, const Skeleton& s, const std::string& json_path) {
  const std::string text = read_file_text(json_path);
  nlohmann::json doc;
  std::string repeated; // a key given twice in the object (JSON keeps the last: refused)
  std::vector<std::string> keys;
  try {
    doc = nlohmann::json::parse(
        text, [&](int depth, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
          if (event == nlohmann::json::parse_event_t::key && depth == 1) {
            const std::string k = parsed.get<std::string>();
            if (repeated.empty() && std::find(keys.begin(), keys.end(), k) != keys.end())
              repeated = k;
            keys.push_back(k);
          }
          return true;
        });
  } catch (const nlohmann::json::parse_error& e) {
    throw Error(json_path, std::string("not valid JSON: ") + e.what());
  }
  if (!repeated.empty())
    throw Error(json_path,
                quoted(std::as_const(repeated)) + " is given twice (which one is meant?)");
  if (!doc.is_object())
    throw Error(json_path, "expected a JSON object {\"Hips\": \"joint name\", ...} mapping "
                           "canonical joint names to skeleton joint names");
  std::map<int, int> chosen; // canonical -> joint (-1 = unmap)
  std::map<int, int> used;   // joint -> canonical
  for (auto it = doc.begin(); it != doc.end(); ++it) {
    const int c = canon_index(it.key());
    if (c < 0) {
      std::string list;
      for (int k = 0; k < kCanonCount; ++k)
        list += (k ? ", " : "") + std::string(kCanonName[k]);
      throw Error(json_path, "unknown canonical joint " + quoted(it.key()) + " (expected one of " +
                                 list + ")");
    }
    int j = -1;
    if (it->is_string()) {
      const std::string jn = it->get<std::string>();
      j = s.find(jn);
      if (j < 0)
        throw Error(json_path,
                    quoted(it.key()) + ": no joint named " + quoted(jn) + " in the skeleton");
      const auto info = humanoid_names::analyse_name(jn);
      if (info.end_site && s.children(j).empty())
        throw Error(json_path, quoted(it.key()) + ": joint " + quoted(jn) +
                                   " is an End Site (a leaf marker), it cannot be mapped");
      if (auto u = used.find(j); u != used.end())
        throw Error(json_path, quoted(kCanonName[u->second]) + " and " + quoted(it.key()) +
                                   " both name joint " + quoted(jn));
      used[j] = c;
    } else if (!it->is_null()) {
      throw Error(json_path, quoted(it.key()) + ": expected a joint name (a string) or null");
    }
    chosen[c] = j;
  }
  const HumanoidMap automatic = m;
  for (auto [c, j] : chosen) {
    // A joint taken by the override leaves the canonical joint that had it automatically.
    if (j >= 0)
      for (int k = 0; k < kCanonCount; ++k)
        if (k != c && m.joint[k] == j && !chosen.count(k)) {
          m.joint[k] = -1;
          m.notes.push_back(std::string("override: ") + kCanonName[k] + " unmapped, its joint " +
                            quoted(s.names[j]) + " was given to " + kCanonName[c]);
        }
    const int before = m.joint[c];
    m.joint[c] = j;
    m.notes.push_back(std::string("override: ") + kCanonName[c] + " = " +
                      (j >= 0 ? quoted(s.names[j]) : std::string("none")) + " (was " +
                      (before >= 0 ? quoted(s.names[before]) : std::string("none")) + ") from " +
                      json_path);
  }
  // The hips are the top of the figure: a map that puts them below another mapped joint (Hips
  // and Head swapped) turns the body inside out (make-motion's walk ran out of memory on one).
  const int hips = m.joint[ci(Canon::Hips)];
  for (int c = 0; c < kCanonCount && hips >= 0; ++c) {
    const int j = m.joint[c];
    if (c == ci(Canon::Hips) || j < 0) continue;
    for (int a = s.parents[hips]; a >= 0; a = s.parents[a])
      if (a == j) {
        const std::string problem = "the map puts Hips (" + quoted(s.names[hips]) + ") below " +
                                    kCanonName[c] + " (" + quoted(s.names[j]) +
                                    ") in the skeleton: no mapped joint may be above the "
                                    "hips";
        m = automatic;
        throw Error(json_path, problem);
      }
  }
}

HumanoidMap map_humanoid(const Skeleton& s, const std::string& override_json) {
  HumanoidMap m = map_humanoid_partial(s);
  if (!override_json.empty()) apply_humanoid_override(m, s, override_json);
  const auto missing = m.missing_required();
  if (!missing.empty()) {
    std::string msg =
        "not a usable humanoid skeleton (" + std::to_string(s.size()) + " joints): missing ";
    for (size_t i = 0; i < missing.size(); ++i)
      msg += (i ? ", " : "") + missing[i];
    for (const auto& n : m.notes)
      if (n.rfind("problem: ", 0) == 0) msg += "; " + n.substr(9);
    if (!override_json.empty())
      msg += "; after the override " + override_json;
    else
      msg += "; a JSON override (canonical name -> joint name; --map for a source or a "
             "make-motion character, --target-map for a target, an eval case's \"map\" / "
             "\"target_map\") can name them";
    throw Error(msg);
  }
  return m;
}

HumanoidMap map_humanoid_of(const Skeleton& s, const std::string& file,
                            const std::string& override_json) {
  try {
    return map_humanoid(s, override_json);
  } catch (const Error& e) {
    if (!e.file().empty() || file.empty()) throw;
    throw Error(file, e.what());
  }
}

HumanoidMap map_character(const Character& c) {
  return map_humanoid_of(c.skeleton, c.source_path, c.map_override);
}

HumanoidMap map_character_partial(const Character& c) {
  HumanoidMap m = map_humanoid_partial(c.skeleton);
  if (!c.map_override.empty()) apply_humanoid_override(m, c.skeleton, c.map_override);
  return m;
}

} // namespace tactile
