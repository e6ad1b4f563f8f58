// The BVH text parser: turns the bytes of a .bvh file into its raw content (joint tree with
// OFFSETs and CHANNELS, frame count, frame time, one row of channel values per frame), in the
// file's own units and angles, without interpreting anything. bvh_import.cpp builds the
// Character and Motion from it; tests and fuzzers can call it on text in memory.
//
// Accepted syntax (keywords are case-sensitive, as in every BVH writer we know):
//   HIERARCHY
//   ROOT name { OFFSET x y z  CHANNELS n c1..cn  (JOINT name { ... })*  (End Site { OFFSET x y z
//   })? } (more ROOT blocks are accepted: a forest) MOTION  Frames: N  Frame Time: dt  then N lines
//   of values
// - Whitespace is any mix of spaces, tabs, CR and LF (CRLF files, mixed endings); a CR not
//   followed by LF ends a line (CR-only files).
// - Joint names are the rest of the line after ROOT/JOINT (3ds Max writes "Bip01 L Thigh").
// - CHANNELS: 0 to 6 distinct names among X/Y/Z position and X/Y/Z rotation, any order, on any
//   joint. An unknown name is an error naming the line and the channel.
// - "{" and "}" may stand alone or touch other words; "Frames:" and "Frame Time:" may have the
//   number attached ("Frames:171").
// - One frame per line: a line with fewer or more values than the channel total is an error
//   (short frame lines are the usual sign of truncation). Blank lines are skipped. Lines after
//   the N-th frame are ignored with a warning.
// Errors: tactile::Error(file, "line L: problem") for every malformed input (unbalanced braces,
// truncated hierarchy or frames, non-numeric or non-finite numbers, zero frames, ...).
#pragma once

#include <Eigen/Core>
#include <string>
#include <string_view>
#include <vector>

namespace tactile::bvh {

enum class Channel : unsigned char {
  Xposition,
  Yposition,
  Zposition,
  Xrotation,
  Yrotation,
  Zrotation
};

inline bool is_rotation(Channel c) {
  return c >= Channel::Xrotation;
}
/// Axis 0, 1, 2 for X, Y, Z of either kind.
inline int axis_of(Channel c) {
  return static_cast<int>(c) % 3;
}
/// "Xposition" ... "Zrotation".
const char* channel_name(Channel c);

struct Joint {
  std::string name; ///< as written; End Sites get "" (the importer names them)
  int parent = -1;  ///< index into BvhFile::joints, parents before children
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  std::vector<Channel> channels;
  int first_channel = 0; ///< column of channels[0] in a frame row
  bool end_site = false;
  int line = 0; ///< line of the ROOT/JOINT/End Site keyword (1-based)
};

struct File {
  std::vector<Joint> joints; ///< depth-first order of the file
  int channel_count = 0;     ///< values per frame
  int frames = 0;
  double frame_time = 0;      ///< seconds
  std::vector<double> values; ///< frames * channel_count, row-major
  std::vector<std::string> warnings;

  double value(int frame, int column) const {
    return values[size_t(frame) * size_t(channel_count) + size_t(column)];
  }
};

/// Parses BVH text. `file` is only used in error messages. Throws tactile::Error.
File parse(std::string_view text, const std::string& file);

} // namespace tactile::bvh
