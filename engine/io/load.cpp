#include "engine/core/error.h"
#include "engine/core/files.h"
#include "engine/io/io.h"

#include <cctype>

namespace tactile {

Asset load_asset(const std::string& path, const LoadOptions& options) {
  const std::string ext = extension_of(path);
  // Every reading error names the file (a check deep in the model may not know it).
  if (ext == ".glb" || ext == ".gltf") return naming_file(path, [&] { return load_gltf(path); });
  if (ext == ".bvh") return naming_file(path, [&] { return load_bvh(path, options); });
  throw Error(path, "unknown file type '" + ext + "' (expected .glb, .gltf or .bvh)");
}

const Motion& select_clip(const Asset& asset, const std::string& which) {
  const std::string& file = asset.character.source_path;
  if (asset.clips.empty())
    throw Error(file, "has no animation clips (take the motion from another file: --motion M)");
  if (which.empty()) return asset.clips.front();
  for (const auto& c : asset.clips)
    if (c.name == which) return c;
  bool numeric = !which.empty();
  for (char ch : which)
    numeric &= std::isdigit(static_cast<unsigned char>(ch)) != 0;
  if (numeric) {
    size_t i = std::stoul(which);
    if (i < asset.clips.size()) return asset.clips[i];
  }
  std::string list;
  for (size_t i = 0; i < asset.clips.size(); ++i)
    list += (i ? ", " : "") + std::to_string(i) + ": '" + asset.clips[i].name + "'";
  throw Error(file, "no clip '" + which + "' (clips: " + list + ")");
}

void save_asset(const std::string& path, const Character& c, const std::vector<Motion>& clips) {
  const std::string ext = extension_of(path);
  if (ext == ".glb") return save_glb(path, c, clips);
  if (ext == ".bvh") {
    if (clips.empty()) throw Error(path, "a BVH needs a motion, none given");
    return save_bvh(path, c.skeleton, clips.front());
  }
  throw Error(path, "unknown output type '" + ext + "' (expected .glb or .bvh)");
}

} // namespace tactile
