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
#include <memory>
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
char g_temp_restore[kTempSlots][kTempPathMax]; // "" = remove; else renamed back to this path
std::atomic<bool> g_temp_reserved[kTempSlots]; // a ScopedTempFile owns the slot
std::atomic<bool> g_temp_used[kTempSlots];     // its path is written: the handler may remove it

// Temporary frame folders (ScopedTempFrameFolder), the same way.
constexpr int kFolderSlots = 4;
struct FolderSlot {
  char folder[kTempPathMax];
  char prefix[64];
  char suffix[32];
  char parent[kTempPathMax]; // removed when empty; "" for none
  std::atomic<int> count;
  std::atomic<bool> reserved, used;
};
FolderSlot g_folders[kFolderSlots];

// Appends text to out (capacity kTempPathMax, NUL-terminated); false when it does not fit.
bool append_text(char* out, size_t& n, const char* text) {
  for (; *text; ++text) {
    if (n + 1 >= kTempPathMax) return false;
    out[n++] = *text;
  }
  out[n] = 0;
  return true;
}

// Removes a frame folder's files, the folder and its empty parent: unlink and rmdir only, and
// the names built by hand (snprintf is not async-signal-safe).
void remove_frame_folder(const FolderSlot& f) {
  char path[kTempPathMax];
  const int count = f.count.load();
  for (int i = 0; i <= count; ++i) {
    size_t n = 0;
    char digits[16];
    int d = 0;
    for (unsigned v = unsigned(i); v > 0 || d < 5; v /= 10)
      digits[d++] = char('0' + v % 10);
    char number[16];
    for (int k = 0; k < d; ++k)
      number[k] = digits[d - 1 - k];
    number[d] = 0;
    if (append_text(path, n, f.folder) && append_text(path, n, "/") &&
        append_text(path, n, f.prefix) && append_text(path, n, number) &&
        append_text(path, n, f.suffix))
      ::unlink(path);
  }
  ::rmdir(f.folder);
  if (f.parent[0]) ::rmdir(f.parent);
}

struct sigaction g_previous[3]; // SIGTERM, SIGHUP, SIGINT before ours
constexpr int kCleanSignals[3] = {SIGTERM, SIGHUP, SIGINT};
volatile sig_atomic_t g_in_handler = 0;

extern "C" void remove_temps_and_die(int sig) {
  const int saved_errno = errno;
  if (!g_in_handler) { // a handler that chains back to ours must not loop
    g_in_handler = 1;
    for (int i = 0; i < kTempSlots; ++i)
      if (g_temp_used[i].load()) {
        if (g_temp_restore[i][0])
          ::rename(g_temp_paths[i], g_temp_restore[i]);
        else
          ::unlink(g_temp_paths[i]);
      }
    for (int i = 0; i < kFolderSlots; ++i)
      if (g_folders[i].used.load()) remove_frame_folder(g_folders[i]);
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

ScopedTempFile::ScopedTempFile(const std::string& path, const std::string& restore_to) {
  if (path.size() >= kTempPathMax || restore_to.size() >= kTempPathMax) return;
  install_temp_cleanup();
  for (int i = 0; i < kTempSlots; ++i) {
    bool expected = false;
    if (!g_temp_reserved[i].compare_exchange_strong(expected, true)) continue;
    std::memcpy(g_temp_paths[i], path.c_str(), path.size() + 1);
    std::memcpy(g_temp_restore[i], restore_to.c_str(), restore_to.size() + 1);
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

ScopedTempFrameFolder::ScopedTempFrameFolder(const std::string& folder, const std::string& prefix,
                                             const std::string& suffix,
                                             const std::string& remove_if_empty) {
  if (folder.size() >= kTempPathMax || prefix.size() >= sizeof FolderSlot::prefix ||
      suffix.size() >= sizeof FolderSlot::suffix || remove_if_empty.size() >= kTempPathMax)
    return;
  install_temp_cleanup();
  for (int i = 0; i < kFolderSlots; ++i) {
    FolderSlot& f = g_folders[i];
    bool expected = false;
    if (!f.reserved.compare_exchange_strong(expected, true)) continue;
    std::memcpy(f.folder, folder.c_str(), folder.size() + 1);
    std::memcpy(f.prefix, prefix.c_str(), prefix.size() + 1);
    std::memcpy(f.suffix, suffix.c_str(), suffix.size() + 1);
    std::memcpy(f.parent, remove_if_empty.c_str(), remove_if_empty.size() + 1);
    f.count.store(0);
    f.used.store(true);
    slot_ = i;
    return;
  }
}

ScopedTempFrameFolder::~ScopedTempFrameFolder() {
  if (slot_ < 0) return;
  g_folders[slot_].used.store(false);
  g_folders[slot_].reserved.store(false);
}

void ScopedTempFrameFolder::set_count(int count) {
  if (slot_ >= 0) g_folders[slot_].count.store(std::max(0, count));
}

void write_both(const std::string& first_path, const std::function<void()>& write_first,
                const std::function<void()>& write_second) {
  // A file already at first_path is kept under a hidden name (a hard link: no copy) until the
  // second output is written, so a failure can put it back.
  std::error_code ec;
  std::string kept;
  if (!is_special_file(first_path) && fs::is_regular_file(first_path, ec)) {
    const fs::path p(first_path);
    const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
    std::string name = "."; // appended piecewise: GCC 12 -Wrestrict misreads the chain of +
    name += p.filename().string();
    name += ".previous-";
    name += std::to_string(::getpid());
    kept = (dir / name).string();
  }
  std::unique_ptr<ScopedTempFile> kept_guard; // registered before the link exists
  if (!kept.empty()) {
    kept_guard = std::make_unique<ScopedTempFile>(kept);
    fs::remove(kept, ec);
    fs::create_hard_link(first_path, kept, ec);
    if (ec) fs::copy_file(first_path, kept, fs::copy_options::overwrite_existing, ec);
    if (ec) { // cannot keep it (a partial copy is removed): as before, a failure then loses it
      fs::remove(kept, ec);
      kept.clear();
    }
  }
  try {
    write_first(); // atomic: on failure the previous file is untouched
  } catch (...) {
    if (!kept.empty()) fs::remove(kept, ec);
    throw;
  }
  // A signal during the second write puts the previous file back, or removes the new one.
  std::unique_ptr<ScopedTempFile> first_guard;
  kept_guard.reset();
  if (!kept.empty())
    kept_guard = std::make_unique<ScopedTempFile>(kept, first_path);
  else if (!is_special_file(first_path))
    first_guard = std::make_unique<ScopedTempFile>(first_path);
  try {
    write_second();
  } catch (...) {
    if (!kept.empty()) {
      fs::rename(kept, first_path, ec); // the previous file back in place
      if (ec) kept_guard.reset();       // it could not be: it stays under the hidden name
    } else if (!is_special_file(first_path)) {
      fs::remove(first_path, ec);
    }
    throw;
  }
  if (!kept.empty()) fs::remove(kept, ec);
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
