#include "engine/generator/bundle.h"

#include "engine/core/error.h"
#include "engine/core/files.h"
#include "engine/generator/character.h"
#include "engine/generator/motions.h"
#include "engine/io/io.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>

namespace tactile::gen {

namespace fs = std::filesystem;

namespace {

const char* motion_description(const std::string& m) {
  if (m == "clap") return "three claps in front of the chest (palm to palm)";
  if (m == "hands-on-hips") return "both hands placed on the hips, held, released";
  if (m == "hand-on-head") return "the right hand on top of the head";
  if (m == "hands-on-knees") return "a forward bend, both hands on the knees";
  if (m == "arms-crossed") return "arms folded, each hand gripping the other upper arm";
  if (m == "hand-on-chest") return "the right hand on the chest";
  if (m == "walk") return "five steps forward (+Z), feet planted, foot-contact flags";
  if (m == "jump") return "crouch, jump, landing (feet leave the ground)";
  if (m == "long") return "a long clip chaining clap, hand-on-head, hand-on-chest, hands-on-hips";
  return "";
}

std::string readme() {
  std::string s;
  s += "# Bundled assets (generated)\n\n";
  s += "Every file here is made by Tactile's own character and motion generator "
       "(engine/generator) and is the project's own data. Regenerate them all, bit for bit, "
       "with:\n\n";
  s += "    ./tactile.sh assets        # = build/tactile make-assets --out assets\n\n";
  s += "A test (`test_generator`, \"[bundle]\") regenerates them into a temporary folder and "
       "compares every byte, so they cannot drift from the code. Conventions: metres, +Y up, "
       "facing +Z, T-pose bind pose, canonical 22-joint skeleton (engine/humanoid).\n\n";
  s += "## characters/\n\n";
  for (const auto& p : bundle_presets()) {
    const int n = p == "average" ? kBundleSourceVertices : kBundleTargetVertices;
    char line[256];
    std::snprintf(line, sizeof line,
                  "- `characters/%s.glb`: preset `%s` (%.2f m), %d vertices, skinned, "
                  "no animation. `tactile make-character --preset %s --vertices %d --out "
                  "characters/%s.glb`\n",
                  p.c_str(), p.c_str(), double(body_preset(p).height), n, p.c_str(), n, p.c_str());
    s += line;
  }
  s += "\n## motions/\n\n";
  s += "Authored on `characters/average.glb`, 30 fps. For each motion M: `motions/M.glb` (the "
       "average character with the clip), `motions/M.bvh` (the clip alone), "
       "`motions/M.contacts.json` (per frame: hand contacts with vertex pairs on the average "
       "mesh, foot-contact flags). `tactile make-motion --character characters/average.glb "
       "--motion M --out motions/M.glb` writes the .glb and the .contacts.json, `--out "
       "motions/M.bvh` the BVH (the same bytes, except for float rounding in the .glb's "
       "buffer: there the character is re-read from its file).\n\n";
  for (const auto& m : motion_names())
    s += "- `" + m + "`: " + motion_description(m) + "\n";
  s += "\nOn the average character every annotated vertex pair is within 5 mm and no hand "
       "sinks deeper than 5 mm into the body at any frame (checked by the tests).\n";
  s += "\n## references/\n\n";
  s += "`references/T/M.bvh`: motion M authored on the target T itself (`tactile make-motion "
       "--character characters/T.glb --motion M --out references/T/M.bvh --no-annotation`): "
       "the same script and timing as `motions/M`, with the contacts placed on T's own "
       "surface. It is the ground truth of the position error in `assets/eval/generated.json` "
       "(the role of the paper's Mixamo ground truth), for T in";
  for (size_t i = 1; i < bundle_presets().size(); ++i)
    s += std::string(i == 1 ? " " : ", ") + bundle_presets()[i];
  s += " and M in";
  for (size_t i = 0; i < bundle_reference_motions().size(); ++i)
    s += std::string(i == 0 ? " " : ", ") + bundle_reference_motions()[i];
  s += ".\n";
  s += "\n## eval/\n\n";
  s += "Case lists for `tactile eval` (written by hand, not by this command; paths relative to "
       "the file): `generated.json` (the 6 contact motions of `average` onto slim, bulky and "
       "child, with `references/` as ground truth), `shared.json` (6 cases over the shared "
       "characters, source clips training never read) and `crossed.json` (89 cases: every "
       "held-out shared clip onto every other shared character and the generated targets). The "
       "last two read `../shared/data` beside the checkout. Tables: main README, \"Methods, "
       "weights and results\".\n";
  return s;
}

void check_unit(const std::string& unit) {
  const auto units = bundle_units();
  if (std::find(units.begin(), units.end(), unit) == units.end()) {
    std::string list;
    for (const auto& u : units)
      list += (list.empty() ? "" : ", ") + u;
    throw Error("unknown asset unit '" + unit + "' (units: " + list + ")");
  }
}

void make_dir(const fs::path& d) {
  std::error_code ec;
  fs::create_directories(d, ec);
  if (ec || !fs::is_directory(d))
    throw Error(d.string(), "cannot create the folder: " + (ec ? ec.message() : "not a folder"));
}

} // namespace

const std::vector<std::string>& bundle_presets() {
  static const std::vector<std::string> p = {"average", "slim", "bulky", "child"};
  return p;
}

const std::vector<std::string>& bundle_reference_motions() {
  static const std::vector<std::string> m = {"clap",           "hands-on-hips", "hand-on-head",
                                             "hands-on-knees", "arms-crossed",  "hand-on-chest"};
  return m;
}

std::vector<std::string> bundle_units() {
  std::vector<std::string> u;
  for (const auto& p : bundle_presets())
    u.push_back("characters/" + p);
  for (const auto& m : motion_names())
    u.push_back("motions/" + m);
  for (size_t p = 1; p < bundle_presets().size(); ++p)
    for (const auto& m : bundle_reference_motions())
      u.push_back("references/" + bundle_presets()[p] + "/" + m);
  u.push_back("README");
  return u;
}

std::vector<std::string> bundle_unit_files(const std::string& unit) {
  check_unit(unit);
  if (unit == "README") return {"README.md"};
  if (unit.rfind("characters/", 0) == 0) return {unit + ".glb"};
  if (unit.rfind("references/", 0) == 0) return {unit + ".bvh"};
  return {unit + ".glb", unit + ".bvh", unit + ".contacts.json"};
}

std::vector<std::string> bundle_files() {
  std::vector<std::string> f;
  for (const auto& u : bundle_units())
    for (const auto& x : bundle_unit_files(u))
      f.push_back(x);
  return f;
}

void write_bundle(const std::string& dir, const std::vector<std::string>& units_in,
                  const ProgressFn& progress) {
  const std::vector<std::string> units = units_in.empty() ? bundle_units() : units_in;
  for (const auto& u : units)
    check_unit(u);
  const fs::path root(dir);
  make_dir(root);
  make_dir(root / "characters");
  make_dir(root / "motions");
  for (const auto& u : units)
    if (u.rfind("references/", 0) == 0) make_dir((root / u).parent_path());

  std::map<std::string, Character> built;
  auto character = [&](const std::string& preset) -> const Character& {
    auto it = built.find(preset);
    if (it != built.end()) return it->second;
    CharacterOptions o;
    o.vertices = preset == "average" ? kBundleSourceVertices : kBundleTargetVertices;
    return built.emplace(preset, make_character(body_preset(preset), o)).first->second;
  };
  for (size_t k = 0; k < units.size(); ++k) {
    const std::string& u = units[k];
    const double f0 = double(k) / double(units.size()), df = 1.0 / double(units.size());
    report_progress(progress, f0, u);
    const std::string base = (root / u).string();
    if (u == "README") {
      write_file_atomic(base + ".md", readme());
    } else if (u.rfind("characters/", 0) == 0) {
      save_glb(base + ".glb", character(u.substr(11)), {});
    } else if (u.rfind("references/", 0) == 0) {
      const std::string rest = u.substr(11);
      const size_t slash = rest.find('/');
      const Character& c = character(rest.substr(0, slash));
      const AuthoredMotion am =
          make_motion(c, rest.substr(slash + 1), [&](double f, const std::string& s) {
            return !progress || progress(f0 + 0.9 * df * f, u + ": " + s);
          });
      save_bvh(base + ".bvh", c.skeleton, am.motion);
    } else {
      const Character& c = character("average");
      const AuthoredMotion am = make_motion(c, u.substr(8), [&](double f, const std::string& s) {
        return !progress || progress(f0 + 0.9 * df * f, u + ": " + s);
      });
      save_glb(base + ".glb", c, {am.motion});
      save_bvh(base + ".bvh", c.skeleton, am.motion);
      write_file_atomic(base + ".contacts.json", am.annotation.to_json().dump() + "\n");
    }
  }
  report_progress(progress, 1.0, "done");
}

} // namespace tactile::gen
