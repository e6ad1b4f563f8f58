// The one error type of Tactile: a message that names the file (when there is one) and the
// problem. Library code throws it; the CLI and the viewer catch it and show what() to the user.
#pragma once

#include <cstdio>
#include <stdexcept>
#include <string>

namespace tactile {

class Error : public std::runtime_error {
public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
  /// "FILE: PROBLEM"
  Error(const std::string& file, const std::string& problem)
      : std::runtime_error(file.empty() ? problem : file + ": " + problem), file_(file) {}
  const std::string& file() const { return file_; }

private:
  std::string file_;
};

/// Thrown when a progress callback asks long work to stop (engine/core/progress.h).
class Cancelled : public Error {
public:
  Cancelled() : Error("cancelled") {}
};

/// Runs f; an Error that names no file (a check deep in the model or the geometry that does not
/// know it) is thrown again with `file` in front. A cancellation stays one.
template <class F> auto naming_file(const std::string& file, F&& f) {
  try {
    return f();
  } catch (const Cancelled&) {
    throw;
  } catch (const Error& e) {
    if (!e.file().empty() || std::string(e.what()).find(file) != std::string::npos) throw;
    throw Error(file, e.what());
  }
}

/// A length in metres for a message, in millimetres with one decimal ("38.0 mm").
inline std::string millimetres(double metres) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.1f mm", metres * 1000.0);
  return buf;
}

} // namespace tactile
