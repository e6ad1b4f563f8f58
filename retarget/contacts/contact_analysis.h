// Everything contact detection finds in a source motion (self-contacts per frame and foot
// contacts), its transfer to a target through the vertex correspondence, and the JSON form that
// `tactile contacts --json` writes.
//
// JSON layout (keys are stable; distances in the source file's units):
//   { "source": path, "clip": name, "fps": f, "frames": n, "height": h,
//     "settings": { "touch_distance": .., "proximity_distance": .., ... (scaled, file units;
//                   "foot_window" in frames at "foot_reference_fps", "foot_window_frames" at
//                   the clip's rate) },
//     "frames_with_contacts": k, "parts": { "LeftHand-Hips": frames, ... },
//     "target": path | null, "target_vertices": n | null,
//     "per_frame": [ { "frame": f,
//                      "contacts": [ { "hand": "LeftHand", "other": "Hips", "intersecting": b,
//                                      "gap": g, "vertex_gap": g, "cosine": c,
//                                      "pairs": [[i, j, distance], ...],
//                                      "target_pairs": [[i', j'], ...]   (with a target) } ],
//                      "feet": { "left_heel": b, "left_toe": b, "right_heel": b,
//                                "right_toe": b } }, ... ] }
#pragma once

#include "engine/core/progress.h"
#include "retarget/contacts/correspondence.h"
#include "retarget/contacts/foot_contacts.h"
#include "retarget/contacts/self_contacts.h"

#include <nlohmann/json.hpp>

#include <map>
#include <string>
#include <vector>

namespace tactile {

struct ContactSettings {
  SelfContactSettings self;
  FootContactSettings feet;
};

struct ContactAnalysis {
  float fps = 30;
  float height = 0;                           ///< source character height (file units)
  ContactSettings settings;                   ///< what produced this analysis
  std::vector<std::vector<SelfContact>> self; ///< per frame, accepted contacts
  FootContacts feet;
  int frames() const { return int(self.size()); }
  /// Frames with at least one self-contact.
  int frames_with_contacts() const;
  /// Per "Hand-Part" name, the number of frames in which that contact occurs.
  std::map<std::string, int> part_frames() const;
};

/// Self-contacts and foot contacts of `m` on the source character (needs a mesh: throws
/// tactile::Error "source needs a mesh" otherwise). `rig` is the source's CanonRig
/// (build_source_rig). progress may cancel.
ContactAnalysis analyze_contacts(const Character& source, const CanonRig& rig, const Motion& m,
                                 const ContactSettings& settings = {},
                                 const ProgressFn& progress = {});

/// Foot contacts only, for a source without a mesh (a BVH skeleton): no self-contacts (every
/// frame's list empty), foot contacts from the skeleton as in analyze_contacts.
ContactAnalysis analyze_foot_contacts(const Character& source, const CanonRig& rig, const Motion& m,
                                      const ContactSettings& settings = {});

/// The JSON of the file comment. `corr` (may be null) adds the transferred pairs;
/// `source_path`, `clip`, `target_path` are informational.
nlohmann::json contacts_to_json(const ContactAnalysis& a, const std::string& source_path,
                                const std::string& clip,
                                const std::vector<uint32_t>* corr = nullptr,
                                const std::string& target_path = {}, int target_vertices = 0);

/// "LeftHand-Hips".
std::string contact_name(const SelfContact& c);

} // namespace tactile
