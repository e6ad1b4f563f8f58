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

/// A length in metres for a message, in millimetres with one decimal ("38.0 mm").
inline std::string millimetres(double metres) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.1f mm", metres * 1000.0);
  return buf;
}

} // namespace tactile
