// The facts `tactile info` reports about a character or motion file (skeleton tree with the
// humanoid map, mesh/skin statistics, clips, height, bind-pose kind, facing, warnings, map notes),
// gathered once as JSON so the text and --json outputs cannot disagree. `tactile demo` reuses it.
#pragma once

#include "engine/core/model.h"
#include "engine/humanoid/humanoid.h"

#include <nlohmann/json.hpp>

#include <string>

namespace tactile::app {

/// Gathers the report for an already loaded asset. `map` may be partial (not usable).
nlohmann::json info_json(const Asset& asset, const HumanoidMap& map);

/// Human-readable report of info_json's object.
std::string info_text(const nlohmann::json& info);

/// Loads `path` (BVH scale `bvh_scale` metres per unit, 0 = automatic), maps it (with the
/// JSON override `map_json` when not empty) and returns info_json. Throws tactile::Error on a
/// bad file or a bad override; an unusable humanoid is reported, not thrown.
nlohmann::json info_for_file(const std::string& path, float bvh_scale = 0.0f,
                             const std::string& map_json = {});

} // namespace tactile::app
