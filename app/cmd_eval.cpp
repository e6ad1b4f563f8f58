// tactile eval: methods x metrics over a list of cases, as the paper's Table 1.
#include "app/cli.h"
#include "app/settings_flags.h"
#include "engine/core/error.h"
#include "engine/core/files.h"
#include "retarget/pipeline/retargeter.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

namespace tactile::cli {
namespace {

struct Case {
  std::string name, source, motion, clip, target, reference;
  std::string map, target_map; ///< humanoid map overrides (Character::map_override)
};

std::vector<Case> read_cases(const std::string& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(read_file_text(path));
  } catch (const nlohmann::json::exception& e) {
    throw Error(path, std::string("not valid JSON: ") + e.what());
  }
  if (j.is_object() && j.contains("cases")) j = j["cases"];
  if (!j.is_array()) throw Error(path, "expected a list of cases");
  std::filesystem::path dir = std::filesystem::path(path).parent_path();
  auto rel = [&](const std::string& p) {
    if (p.empty() || std::filesystem::path(p).is_absolute()) return p;
    return (dir / p).lexically_normal().string();
  };
  std::vector<Case> cases;
  static const std::set<std::string> known = {"name",   "source",    "motion", "clip",
                                              "target", "reference", "map",    "target_map"};
  for (size_t i = 0; i < j.size(); ++i) {
    const auto& c = j[i];
    const std::string which = "case " + std::to_string(i);
    if (!c.is_object()) throw Error(path, which + " is not an object");
    // A misspelt key ("refrence") would quietly measure against copy instead: refused.
    for (auto it = c.begin(); it != c.end(); ++it) {
      if (!known.count(it.key()))
        throw Error(
            path, which + " has an unknown key \"" + it.key() +
                      "\" (keys: name, source, motion, clip, target, reference, map, target_map)");
      if (!it.value().is_string() && !(it.key() == "clip" && it.value().is_number_integer()))
        throw Error(path, which + ": \"" + it.key() + "\" must be a string");
    }
    auto str = [&](const char* k) {
      return c.contains(k) && c[k].is_string() ? c[k].get<std::string>() : std::string();
    };
    Case k{str("name"),        rel(str("source")),    rel(str("motion")), str("clip"),
           rel(str("target")), rel(str("reference")), rel(str("map")),    rel(str("target_map"))};
    if (c.contains("clip") && c["clip"].is_number_integer())
      k.clip = std::to_string(c["clip"].get<int>());
    if (k.name.empty()) k.name = "case " + std::to_string(i);
    if (k.source.empty() || k.target.empty())
      throw Error(path, "case " + std::to_string(i) + " needs \"source\" and \"target\"");
    // A map override's file is read once a case runs: a missing one is refused before any.
    for (const auto& [key, file] : {std::pair{"map", k.map}, std::pair{"target_map", k.target_map}})
      if (!file.empty() && !std::filesystem::exists(file))
        throw Error(path, which + ": \"" + key + "\" file not found: " + file);
    for (const Case& other : cases)
      if (other.name == k.name)
        throw Error(path, which + " repeats the name \"" + k.name + "\" (rows must be told apart)");
    cases.push_back(k);
  }
  if (cases.empty()) throw Error(path, "no cases");
  return cases;
}

const char* kKeys[] = {"penetration", "contact_error", "foot_accuracy", "position_error",
                       "penetration_rate"};

double metric(const Metrics& m, int k) {
  switch (k) {
  case 0:
    return m.penetration;
  case 1:
    return m.contact_error;
  case 2:
    return m.foot_accuracy;
  case 3:
    return m.position_error;
  default:
    return m.penetration_rate;
  }
}

std::string fmt(double v) {
  if (std::isnan(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, std::abs(v) >= 0.01 || v == 0 ? "%.4f" : "%.3e", v);
  return b;
}

// Frames per second: whole numbers from 100 up (copy runs take microseconds per frame).
std::string fmt_fps(double v) {
  if (std::isnan(v)) return "-";
  char b[32];
  std::snprintf(b, sizeof b, v >= 100 ? "%.0f" : "%.1f", v);
  return b;
}

int run(int argc, char** argv) {
  std::string cases_path, json_out, md_out;
  std::vector<std::string> methods;
  bool quiet = false;
  SettingsFlags sf;
  ArgParser p(
      "eval", "--cases CASES.json [--methods copy,copy-ik,optimize] [--json OUT] [--markdown OUT]",
      "Retargets every case with every method and prints a table like the paper's\n"
      "Table 1 (methods x metrics, mean over cases) plus per-case rows. CASES.json is a\n"
      "list of {\"name\", \"source\", \"motion\" or \"clip\", \"target\"}, paths relative to it,\n"
      "with an optional \"reference\": the ground truth (the motion authored on the target)\n"
      "that position_error is measured against (without one: against copy), and optional\n"
      "\"map\" / \"target_map\": humanoid map overrides (as --map, --target-map). The method\n"
      "name `reference` scores that ground truth itself (no row values for cases without\n"
      "one): what the motion authored on the target gets on the same metrics.");
  p.option("--cases", "FILE", "the cases (JSON list)", &cases_path)
      .multi("--methods", "LIST",
             "comma-separated methods (default copy,copy-ik,optimize; `reference`: the cases' "
             "ground truth)",
             &methods, true)
      .option("--json", "OUT", "write the table and per-case metrics as JSON", &json_out)
      .option("--markdown", "OUT", "write the table as Markdown", &md_out)
      .flag("--quiet", "no progress bar", &quiet);
  sf.declare(p, false);
  if (!p.parse(argc, argv)) return 0;
  if (cases_path.empty()) throw UsageError("--cases is required");
  if (methods.empty()) methods = {"copy", "copy-ik", "optimize"};
  std::vector<RetargetSettings> settings;
  std::vector<char> is_reference; // the pseudo-method `reference`: the case's ground truth
  for (const auto& m : methods) {
    RetargetSettings s = sf.apply();
    is_reference.push_back(m == "reference");
    try {
      if (!is_reference.back()) s.method = parse_method(m);
      validate(s);
    } catch (const Error& e) {
      throw UsageError(e.what());
    }
    settings.push_back(s);
  }
  if (!json_out.empty()) check_writable(json_out);
  if (!md_out.empty()) check_writable(md_out);
  auto cases = read_cases(cases_path);

  // results[case][method]
  std::vector<std::vector<RetargetResult>> results(cases.size());
  std::vector<std::vector<std::string>> warnings(cases.size()); // per case
  ProgressBar bar("eval", quiet);
  const double per_case = 1.0 / cases.size();
  auto run_case = [&](size_t c) {
    const Case& k = cases[c];
    LoadedInputs in = load_inputs(k.source, k.motion, k.clip, k.target, sf.bvh_scale_checked());
    in.source.character.map_override = k.map;
    in.target.character.map_override = k.target_map;
    Motion gt;
    RunOptions options;
    if (!k.reference.empty()) {
      gt = load_reference(in.target.character.skeleton, k.reference);
      options.reference = &gt;
    }
    double base = c * per_case;
    Retargeter rt(in.source.character, in.motion, in.target.character,
                  [&](double f, const std::string&) {
                    return bar.update(base + per_case * 0.3 * f, k.name + ": contacts");
                  });
    warnings[c] = in.warnings; // the loaders', then the Retargeter's
    warnings[c].insert(warnings[c].end(), rt.warnings().begin(), rt.warnings().end());
    for (size_t m = 0; m < settings.size(); ++m) {
      double mb = base + per_case * (0.3 + 0.7 * m / settings.size());
      auto progress = [&](double f, const std::string&) {
        return bar.update(mb + per_case * 0.7 / settings.size() * f, k.name + ": " + methods[m]);
      };
      if (is_reference[m]) {
        RetargetResult r;
        r.settings = settings[m];
        r.frames_per_second = NAN;
        if (options.reference) {
          r.metrics = rt.evaluate(gt, &gt, progress);
        } else {
          Metrics& x = r.metrics; // no ground truth: nothing to score
          x.penetration = x.contact_error = x.foot_accuracy = x.position_error =
              x.penetration_rate = NAN;
        }
        results[c].push_back(std::move(r));
        continue;
      }
      results[c].push_back(rt.run(settings[m], progress, options));
    }
  };
  for (size_t c = 0; c < cases.size(); ++c) {
    try {
      run_case(c);
    } catch (const Cancelled&) {
      throw;
    } catch (const Error& e) {
      // Which case it was (a map or reference file can serve several).
      throw Error("case \"" + cases[c].name + "\" of " + cases_path + ": " + e.what());
    }
  }
  bar.finish();
  // Each warning once, with the first case that gave it (a file's loader warnings come with
  // every case that reads it; the JSON keeps them per case).
  std::set<std::string> printed;
  for (size_t c = 0; c < cases.size(); ++c)
    for (const auto& w : warnings[c])
      if (printed.insert(w).second)
        std::fprintf(stderr, "warning: %s: %s\n", cases[c].name.c_str(), w.c_str());

  // Means over cases (NaN values, e.g. no contact frames, are left out of a mean).
  std::vector<std::array<double, 5>> mean(settings.size());
  std::vector<double> fps(settings.size(), 0);
  std::vector<int> scored(settings.size(), 0); // cases with figures (`reference`: with one)
  for (size_t m = 0; m < settings.size(); ++m) {
    for (int k = 0; k < 5; ++k) {
      double s = 0;
      int n = 0;
      for (size_t c = 0; c < cases.size(); ++c) {
        double v = metric(results[c][m].metrics, k);
        if (!std::isnan(v)) s += v, ++n;
      }
      mean[m][k] = n ? s / n : NAN;
      if (k == 0) scored[m] = n;
    }
    for (size_t c = 0; c < cases.size(); ++c)
      fps[m] += results[c][m].frames_per_second; // NaN for `reference`
    fps[m] /= cases.size();
  }

  std::ostringstream md;
  md << "| method | penetration | contact_error | foot_accuracy | position_error | "
        "penetration_rate | frames/s |\n"
     << "|---|---|---|---|---|---|---|\n";
  for (size_t m = 0; m < settings.size(); ++m) {
    md << "| " << methods[m];
    if (scored[m] < int(cases.size()))
      md << " (" << scored[m] << " of " << cases.size() << " cases)";
    for (int k = 0; k < 5; ++k)
      md << " | " << fmt(mean[m][k]);
    md << " | " << fmt_fps(fps[m]) << " |\n";
  }
  md << "\nPer case:\n\n| case | method | penetration | contact_error | foot_accuracy | "
        "position_error | penetration_rate |\n"
     << "|---|---|---|---|---|---|---|\n";
  for (size_t c = 0; c < cases.size(); ++c)
    for (size_t m = 0; m < settings.size(); ++m) {
      md << "| " << cases[c].name << " | " << methods[m];
      for (int k = 0; k < 5; ++k)
        md << " | " << fmt(metric(results[c][m].metrics, k));
      md << " |\n";
    }
  std::fputs(md.str().c_str(), stdout);
  if (!md_out.empty()) write_file_atomic(md_out, md.str());
  if (!json_out.empty()) {
    nlohmann::json j;
    j["cases_file"] = cases_path;
    j["settings"] = settings_to_json(settings.front());
    for (size_t m = 0; m < settings.size(); ++m) {
      nlohmann::json row;
      for (int k = 0; k < 5; ++k)
        row[kKeys[k]] = std::isnan(mean[m][k]) ? nlohmann::json() : nlohmann::json(mean[m][k]);
      row["frames_per_second"] = fps[m];
      row["cases_scored"] = scored[m];
      j["mean"][methods[m]] = row;
    }
    for (size_t c = 0; c < cases.size(); ++c) {
      nlohmann::json cj;
      cj["name"] = cases[c].name;
      cj["warnings"] = warnings[c];
      for (size_t m = 0; m < settings.size(); ++m) {
        nlohmann::json mj = metrics_to_json(results[c][m].metrics);
        mj.erase("per_frame");
        mj["frames_per_second"] = results[c][m].frames_per_second;
        cj["methods"][methods[m]] = mj;
      }
      j["cases"].push_back(cj);
    }
    write_file_atomic(json_out, j.dump(2) + "\n");
  }
  return 0;
}

} // namespace

TACTILE_COMMAND("eval", "evaluate methods over cases (Table 1)", run);

} // namespace tactile::cli
