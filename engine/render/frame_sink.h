// Where rendered frames go: an H.264 .mp4 through an `ffmpeg` child process, or numbered PNG
// files in a folder. Both are all-or-nothing: the video is written to a temporary name in the
// output folder and renamed on success; PNGs go to a temporary subfolder and are moved into place
// on success. A sink destroyed before finish() (an error, a cancel) removes what it wrote.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

namespace tactile::render {

enum class OutputKind { Video, PngFolder };

struct OutputOptions {
  std::string path; ///< OUT.mp4 (also .mov/.mkv), or a folder (trailing '/', existing folder or no
                    ///< extension)
  /// The ffmpeg executable; empty = $TACTILE_FFMPEG, else "ffmpeg" on PATH.
  std::string ffmpeg;
  int crf = 18;                    ///< x264 quality (lower = better, bigger)
  std::string preset = "veryfast"; ///< x264 speed preset
};

/// Video or PNG folder, from the path. Throws tactile::Error for an unknown file extension.
OutputKind output_kind(const std::string& path);

/// Why the file at `path` is not a whole MP4 ("" when it is): its top-level boxes must tile the
/// file and include the index ('moov') and the media data ('mdat'). ffmpeg exits 0 when a full
/// disk stops it writing the index, so the video sink checks its file with this.
std::string mp4_incomplete(const std::string& path);

/// Checks everything that can be checked before rendering: the output folder exists and is
/// writable, video sizes are even (H.264 yuv420p), ffmpeg is found. Throws tactile::Error with a
/// message naming the problem and what to do.
void check_output(const OutputOptions& out, int width, int height);

/// Resolves OutputOptions::ffmpeg to an executable path; throws tactile::Error when not found.
std::string find_ffmpeg(const std::string& requested);

class FrameSink {
public:
  virtual ~FrameSink() = default;
  /// One frame, RGBA8, width*height*4 bytes, row 0 at the top. Throws tactile::Error on failure
  /// (disk full, ffmpeg died: with ffmpeg's message).
  virtual void write(const uint8_t* rgba) = 0;
  /// Commits the output (closes the video / moves the PNGs into place). Throws on failure, in
  /// which case nothing is left at the output path.
  virtual void finish() = 0;
  /// Frames written so far.
  virtual int frames() const = 0;
};

/// Opens the sink for out.path (check_output is called first). fps is the video frame rate.
std::unique_ptr<FrameSink> open_sink(const OutputOptions& out, int width, int height, float fps);

/// Encodes RGBA8 (top row first) as PNG bytes.
std::string encode_png(const uint8_t* rgba, int width, int height);

} // namespace tactile::render
