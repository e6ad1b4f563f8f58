// File helpers: whole-file reads and atomic writes (temporary file in the same folder, then
// rename), so an interrupted or failed export never leaves a half-written output behind.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace tactile {

/// Reads a whole file. Throws tactile::Error naming the file when it is missing or unreadable.
std::vector<unsigned char> read_file_bytes(const std::string& path);
std::string read_file_text(const std::string& path);

/// Writes `bytes` to `path` atomically. Throws tactile::Error naming the file when the folder
/// is missing or unwritable; on failure nothing is left at `path` (an old file stays intact).
/// A path that exists and is no regular file (/dev/null, a FIFO) or is a symbolic link is
/// written directly, never replaced, and a failed write (/dev/full) throws; "/dev/stdout" is
/// written to the process's standard output, after what it printed before.
void write_file_atomic(const std::string& path, const void* bytes, size_t size);
void write_file_atomic(const std::string& path, const std::string& text);

/// Checks before long work that `path` can be created (folder exists and is writable).
/// Throws tactile::Error naming the file otherwise.
void check_writable(const std::string& path);

/// A temporary output file (a write in progress) removed when the process is ended by SIGTERM,
/// SIGHUP or SIGINT before its owner renames or deletes it: registered while in scope. At most
/// 16 at once are tracked (more are simply not cleaned up on a signal). Each one puts the
/// clean-up handler in front of the signal's current handler, which it then calls (or, for
/// none, ends the process as the signal would); an ignored signal stays ignored.
class ScopedTempFile {
public:
  /// With `restore_to`, the signal renames `path` to it instead (a kept earlier file put back).
  explicit ScopedTempFile(const std::string& path, const std::string& restore_to = "");
  ~ScopedTempFile();
  ScopedTempFile(const ScopedTempFile&) = delete;
  ScopedTempFile& operator=(const ScopedTempFile&) = delete;

private:
  int slot_ = -1;
};

/// A temporary folder of numbered files (frames being rendered) removed when the process is
/// ended by SIGTERM, SIGHUP or SIGINT while it is in scope: the files
/// `<folder>/<prefix><index, at least 5 digits><suffix>` for index 0 .. the count last set
/// (the one being written included), then the folder, then `remove_if_empty` when it is empty
/// by then (an output folder the writer created). At most 4 at once are tracked. The same
/// signal handling as ScopedTempFile.
class ScopedTempFrameFolder {
public:
  ScopedTempFrameFolder(const std::string& folder, const std::string& prefix,
                        const std::string& suffix, const std::string& remove_if_empty = "");
  ~ScopedTempFrameFolder();
  ScopedTempFrameFolder(const ScopedTempFrameFolder&) = delete;
  ScopedTempFrameFolder& operator=(const ScopedTempFrameFolder&) = delete;
  /// Files 0 .. count-1 are written (file `count` may be in progress).
  void set_count(int count);

private:
  int slot_ = -1;
};

/// Runs `write_first` then `write_second` (each writes one output, e.g. a file and its report);
/// when the second throws, the first's file is removed again (unless it is a device or FIFO)
/// before the error goes on: a command never leaves half of its outputs. A file that was at
/// first_path before is put back then (kept meanwhile under a hidden hard link in its folder),
/// so a failed command leaves the earlier outputs as they were; so does SIGTERM, SIGHUP or
/// SIGINT during the second write (the first's new file removed or the earlier one put back).
void write_both(const std::string& first_path, const std::function<void()>& write_first,
                const std::function<void()>& write_second);

/// True when `path` is written in place rather than replaced: it exists and is neither a
/// regular file nor a folder (a device, a FIFO), or it is a symbolic link (/dev/stdout, which
/// may point at a pipe, a terminal or the file a shell redirected to).
bool is_special_file(const std::string& path);

/// Lower-case extension with the dot, e.g. ".glb"; empty when none.
std::string extension_of(const std::string& path);

} // namespace tactile
