// Contact annotations of an authored motion: per frame, which body parts touch (hand group vs
// another group, canonical joint names), the vertex pairs on the character's mesh, and the foot
// contact flags; plus the check that the pairs really touch and no hand sinks into the body.
//
// JSON layout (keys as the contact detector's `tactile contacts --json`, distances in metres):
//   { "format": "tactile-contact-annotation", "version": 1,
//     "character": name, "vertices": n, "motion": name, "fps": 30, "frames": f,
//     "touch_distance": 0.005,
//     "per_frame": [ { "frame": i,
//                      "contacts": [ { "hand": "LeftHand", "other": "Hips",
//                                      "pairs": [[hand_vertex, other_vertex, distance], ...] } ],
//                      "feet": { "left_heel": b, "left_toe": b, "right_heel": b,
//                                "right_toe": b } }, ... ] }
// A pair's vertices belong (skinning weight >= 0.5) to the joints named by "hand" and "other".
#pragma once

#include "engine/core/model.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace tactile::gen {

struct ContactPair {
  int hand_vertex = 0;
  int other_vertex = 0;
  float distance = 0; ///< metres, on the authored character at that frame
};

struct ContactEntry {
  std::string hand;  ///< "LeftHand" or "RightHand"
  std::string other; ///< joint name of the touched group
  std::vector<ContactPair> pairs;
};

struct FootFlags {
  bool left_heel = true, left_toe = true, right_heel = true, right_toe = true;
};

struct FrameAnnotation {
  std::vector<ContactEntry> contacts;
  FootFlags feet;
};

struct MotionAnnotation {
  std::string character;
  int vertices = 0;
  std::string motion;
  float fps = 30;
  float touch_distance = 0.005f;
  std::vector<FrameAnnotation> frames;

  nlohmann::json to_json() const;
  /// Parses the layout above; throws tactile::Error naming `file` on a malformed document.
  static MotionAnnotation from_json(const nlohmann::json& j, const std::string& file = {});
  /// Number of frames with at least one contact.
  int contact_frames() const;
};

struct AnnotationCheck {
  float max_pair_distance = 0; ///< over all annotated pairs (metres)
  int pairs = 0;
  int contact_frames = 0;
  float max_hand_depth = 0; ///< deepest hand vertex inside another body part, over all frames
  int worst_depth_frame = -1;
  std::string problem; ///< empty when every index and name is valid
};

/// Poses the character at every frame (LBS) and measures the annotated pairs and how deep each
/// hand's vertices (weight >= 0.5) go into the other body parts (every part except that hand,
/// its forearm and its fingers), within `depth_radius` of each hand vertex.
AnnotationCheck check_annotation(const Character& c, const Motion& m, const MotionAnnotation& a,
                                 float depth_radius = 0.03f);

} // namespace tactile::gen
