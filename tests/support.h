// Shared helpers for the Catch2 suites: where the shared data and the built binary are, a clean
// skip when data is absent, temporary folders, and running the tactile CLI.
#pragma once

#include <catch2/catch.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace tactile::test {

/// ../shared/data beside the checkout, or $TACTILE_DATA when set.
inline std::string shared_data() {
  if (const char* e = std::getenv("TACTILE_DATA")) return e;
  return TACTILE_SHARED_DATA;
}
inline bool have_shared_data() {
  return std::filesystem::exists(shared_data() + "/SOURCES.md");
}
inline std::string data_path(const std::string& rel) {
  return shared_data() + "/" + rel;
}
inline std::string source_path(const std::string& rel) {
  return std::string(TACTILE_SOURCE_DIR) + "/" + rel;
}
inline std::string tactile_binary() {
  return std::string(TACTILE_BINARY_DIR) + "/tactile";
}

/// A shell command running the tactile binary (quoted) with `args`.
inline std::string tactile_cmd(const std::string& args) {
  // Appended piecewise: "'" + std::string&& trips GCC 12's -Wrestrict false positive.
  std::string cmd = "'";
  cmd += tactile_binary();
  cmd += "' ";
  cmd += args;
  return cmd;
}

/// A fresh temporary folder, removed at scope end.
struct TempDir {
  std::filesystem::path path;
  TempDir() {
    path = std::filesystem::temp_directory_path() /
           ("tactile-test-" + std::to_string(std::rand()) + "-" +
            std::to_string(reinterpret_cast<uintptr_t>(this) & 0xffffff));
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return (path / name).string(); }
};

/// Runs a shell command, captures stdout+stderr, returns the exit code.
inline int run_command(const std::string& cmd, std::string* output = nullptr) {
  std::string full = cmd + " 2>&1";
  FILE* p = popen(full.c_str(), "r");
  if (!p) return -1;
  std::string out;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0)
    out.append(buf, n);
  int rc = pclose(p);
  if (output) *output = out;
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

} // namespace tactile::test

/// Skips the rest of a test case cleanly; ctest reports it as skipped.
#define TACTILE_SKIP(msg)                                                                          \
  do {                                                                                             \
    std::printf("TACTILE-SKIP: %s\n", std::string(msg).c_str());                                   \
    return;                                                                                        \
  } while (0)

#define REQUIRE_SHARED_DATA()                                                                      \
  do {                                                                                             \
    if (!tactile::test::have_shared_data())                                                        \
      TACTILE_SKIP("shared data folder absent: " + tactile::test::shared_data());                  \
  } while (0)
