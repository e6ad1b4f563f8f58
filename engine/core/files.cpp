#include "engine/core/files.h"

#include "engine/core/error.h"

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <unistd.h>

namespace tactile {
namespace fs = std::filesystem;

namespace {

// Temporary outputs to remove on a terminating signal: fixed storage, so the handler only reads
// plain memory and calls unlink (async-signal-safe).
constexpr int kTempSlots = 16;
constexpr size_t kTempPathMax = 4096;
char g_temp_paths[kTempSlots][kTempPathMax];
std::atomic<bool> g_temp_reserved[kTempSlots]; // a ScopedTempFile owns the slot
std::atomic<bool> g_temp_used[kTempSlots];     // its path is written: the handler may remove it

struct sigaction g_previous[3]; // SIGTERM, SIGHUP, SIGINT before ours
constexpr int kCleanSignals[3] = {SIGTERM, SIGHUP, SIGINT};
volatile sig_atomic_t g_in_handler = 0;

extern "C" void remove_temps_and_die(int sig) {
  const int saved_errno = errno;
  if (!g_in_handler) { // a handler that chains back to ours must not loop
    g_in_handler = 1;
    for (int i = 0; i < kTempSlots; ++i)
      if (g_temp_used[i].load()) ::unlink(g_temp_paths[i]);
    for (int k = 0; k < 3; ++k) {
      if (kCleanSignals[k] != sig) continue;
      const struct sigaction& old = g_previous[k];
      if (!(old.sa_flags & SA_SIGINFO) && old.sa_handler != SIG_DFL && old.sa_handler != SIG_IGN) {
        old.sa_handler(sig); // whoever handled it before us (a test framework)
        g_in_handler = 0;
        errno = saved_errno;
        return;
      }
    }
  }
  std::signal(sig, SIG_DFL);
  std::raise(sig);
  errno = saved_errno;
}

// Puts our handler in front of whatever handles the signal now (again, when someone replaced
// it since: a test framework sets its own per test). An ignored signal stays ignored.
void install_temp_cleanup() {
  for (int k = 0; k < 3; ++k) {
    struct sigaction old {};
    if (::sigaction(kCleanSignals[k], nullptr, &old) != 0) continue;
    if (old.sa_handler == SIG_IGN || old.sa_handler == remove_temps_and_die) continue;
    g_previous[k] = old;
    struct sigaction sa {};
    sa.sa_handler = remove_temps_and_die;
    sa.sa_flags = SA_RESTART;
    sigemptyset(&sa.sa_mask);
    ::sigaction(kCleanSignals[k], &sa, nullptr);
  }
}

} // namespace

ScopedTempFile::ScopedTempFile(const std::string& path) {
  if (path.size() >= kTempPathMax) return;
  install_temp_cleanup();
  for (int i = 0; i < kTempSlots; ++i) {
    bool expected = false;
    if (!g_temp_reserved[i].compare_exchange_strong(expected, true)) continue;
    std::memcpy(g_temp_paths[i], path.c_str(), path.size() + 1);
    g_temp_used[i].store(true);
    slot_ = i;
    return;
  }
}

ScopedTempFile::~ScopedTempFile() {
  if (slot_ < 0) return;
  g_temp_used[slot_].store(false);
  g_temp_reserved[slot_].store(false);
}

void write_both(const std::string& first_path, const std::function<void()>& write_first,
                const std::function<void()>& write_second) {
  write_first();
  try {
    write_second();
  } catch (...) {
    std::error_code ec;
    if (!is_special_file(first_path)) fs::remove(first_path, ec);
    throw;
  }
}

bool is_special_file(const std::string& path) {
  std::error_code ec;
  const fs::file_status link = fs::symlink_status(path, ec);
  if (ec || !fs::exists(link)) return false;
  if (fs::is_symlink(link)) { // /dev/stdout: never renamed over, whatever it points to
    const fs::file_status st = fs::status(path, ec);
    return !ec && !fs::is_directory(st);
  }
  return !fs::is_regular_file(link) && !fs::is_directory(link);
}

std::vector<unsigned char> read_file_bytes(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(path, "file not found");
  if (fs::is_directory(path, ec)) throw Error(path, "is a folder, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path, std::string("cannot open: ") + std::strerror(errno));
  std::vector<unsigned char> data((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
  if (in.bad()) throw Error(path, "read failed");
  return data;
}

std::string read_file_text(const std::string& path) {
  auto b = read_file_bytes(path);
  return std::string(b.begin(), b.end());
}

std::string extension_of(const std::string& path) {
  std::string e = fs::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

void check_writable(const std::string& path) {
  if (path.empty()) throw Error("output path is empty");
  if (path == "/dev/stdout") return; // written through the open standard output
  if (is_special_file(path)) {       // written in place: its folder (/dev) needs no write access
    if (::access(path.c_str(), W_OK) != 0) throw Error(path, "output is not writable");
    return;
  }
  fs::path p(path);
  fs::path dir = p.parent_path();
  if (dir.empty()) dir = ".";
  std::error_code ec;
  if (!fs::exists(dir, ec)) throw Error(path, "output folder " + dir.string() + " does not exist");
  if (!fs::is_directory(dir, ec)) throw Error(path, dir.string() + " is not a folder");
  if (fs::is_directory(p, ec)) throw Error(path, "output path is a folder");
  if (::access(dir.c_str(), W_OK) != 0) throw Error(path, "output folder is not writable");
  if (fs::exists(p, ec) && ::access(p.c_str(), W_OK) != 0)
    throw Error(path, "output file exists and is not writable");
}

void write_file_atomic(const std::string& path, const void* bytes, size_t size) {
  if (path == "/dev/stdout") { // the process's own standard output, in order with its prints
    const bool ok =
        (size == 0 || std::fwrite(bytes, 1, size, stdout) == size) && std::fflush(stdout) == 0;
    if (!ok) throw Error(path, std::string("write failed: ") + std::strerror(errno));
    return;
  }
  if (is_special_file(path)) { // a device or FIFO: written in place, never replaced
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) throw Error(path, std::string("cannot open: ") + std::strerror(errno));
    size_t written = size ? std::fwrite(bytes, 1, size, f) : 0;
    bool ok = written == size;
    ok = (std::fflush(f) == 0) && ok;
    const int err = errno;
    ok = (std::fclose(f) == 0) && ok;
    if (!ok) throw Error(path, std::string("write failed: ") + std::strerror(err));
    return;
  }
  check_writable(path);
  fs::path p(path);
  std::random_device rd;
  std::string tmp = (p.parent_path().empty() ? fs::path(".") : p.parent_path()).string() + "/." +
                    p.filename().string() + ".tmp" + std::to_string(rd() % 1000000);
  ScopedTempFile guard(tmp);
  FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw Error(path, std::string("cannot create: ") + std::strerror(errno));
  size_t written = size ? std::fwrite(bytes, 1, size, f) : 0;
  bool ok = written == size;
  ok = (std::fflush(f) == 0) && ok;
  ok = (std::fclose(f) == 0) && ok;
  if (!ok) {
    std::remove(tmp.c_str());
    throw Error(path, "write failed (disk full?)");
  }
  std::error_code ec;
  fs::rename(tmp, p, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw Error(path, "cannot rename temporary file: " + ec.message());
  }
}

void write_file_atomic(const std::string& path, const std::string& text) {
  write_file_atomic(path, text.data(), text.size());
}

} // namespace tactile
