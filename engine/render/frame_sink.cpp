#include "engine/render/frame_sink.h"

#include "engine/core/error.h"
#include "engine/core/files.h"

#include <stb_image_write.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <memory>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

extern char** environ;

namespace tactile::render {

namespace fs = std::filesystem;

namespace {

bool is_video_ext(const std::string& ext) {
  return ext == ".mp4" || ext == ".mov" || ext == ".mkv";
}

std::string tail_of_file(const std::string& path, size_t max_chars = 600) {
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return {};
  std::string s;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0)
    s.append(buf, n);
  std::fclose(f);
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r'))
    s.pop_back();
  if (s.size() > max_chars) {
    s.erase(0, s.size() - max_chars);
    s.insert(0, 3, '.');
  }
  return s;
}

std::string unique_suffix() {
  return std::to_string(::getpid()) + "-" + std::to_string(std::rand() % 100000);
}

class VideoSink : public FrameSink {
public:
  VideoSink(const OutputOptions& out, int w, int h, float fps) : w_(w), h_(h), final_(out.path) {
    fs::path p(out.path);
    fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
    std::string name = "."; // appended piecewise: GCC 12 -Wrestrict misreads the chain of +
    name += p.stem().string();
    name += ".partial-";
    name += unique_suffix();
    name += p.extension().string();
    tmp_ = (dir / name).string();
    log_ = (fs::temp_directory_path() / ("tactile-ffmpeg-" + unique_suffix() + ".log")).string();
    tmp_guard_ = std::make_unique<ScopedTempFile>(tmp_);
    log_guard_ = std::make_unique<ScopedTempFile>(log_);
    std::string exe = find_ffmpeg(out.ffmpeg);
    char size[32], rate[32], crf[16];
    std::snprintf(size, sizeof size, "%dx%d", w, h);
    std::snprintf(rate, sizeof rate, "%g", double(fps));
    std::snprintf(crf, sizeof crf, "%d", out.crf);
    std::vector<std::string> args = {exe,         "-hide_banner", "-loglevel",  "error",
                                     "-nostdin",  "-y",           "-f",         "rawvideo",
                                     "-pix_fmt",  "rgba",         "-s",         size,
                                     "-r",        rate,           "-i",         "-",
                                     "-an",       "-c:v",         "libx264",    "-preset",
                                     out.preset,  "-crf",         crf,          "-pix_fmt",
                                     "yuv420p",   "-movflags",    "+faststart", "-fflags",
                                     "+bitexact", "-flags:v",     "+bitexact",  tmp_};
    std::vector<char*> argv;
    for (auto& a : args)
      argv.push_back(a.data());
    argv.push_back(nullptr);

    int fds[2];
    if (::pipe(fds) != 0)
      throw Error(final_, std::string("cannot create a pipe: ") + std::strerror(errno));
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, fds[0], 0);
    posix_spawn_file_actions_addclose(&fa, fds[1]);
    posix_spawn_file_actions_addclose(&fa, fds[0]);
    posix_spawn_file_actions_addopen(&fa, 1, log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    int rc = posix_spawn(&pid_, exe.c_str(), &fa, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    ::close(fds[0]);
    if (rc != 0) {
      ::close(fds[1]);
      std::remove(log_.c_str());
      throw Error(final_, "cannot start " + exe + ": " + std::strerror(rc));
    }
    fd_ = fds[1];
    ::fcntl(fd_, F_SETFD, FD_CLOEXEC);
    old_sigpipe_ = std::signal(SIGPIPE, SIG_IGN); // a dying ffmpeg must not kill us
  }

  ~VideoSink() override {
    if (!done_) abort_output();
    if (old_sigpipe_ != SIG_ERR) std::signal(SIGPIPE, old_sigpipe_);
    std::remove(log_.c_str());
  }

  void write(const uint8_t* rgba) override {
    size_t left = size_t(w_) * size_t(h_) * 4;
    const uint8_t* p = rgba;
    while (left > 0) {
      ssize_t n = ::write(fd_, p, left);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        std::string msg = wait_child();
        abort_output();
        throw Error(final_, "ffmpeg stopped while encoding" + (msg.empty() ? "" : ": " + msg));
      }
      p += n;
      left -= size_t(n);
    }
    ++frames_;
  }

  void finish() override {
    ::close(fd_);
    fd_ = -1;
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      std::string msg = tail_of_file(log_);
      abort_output();
      throw Error(final_, "ffmpeg failed" + (msg.empty() ? "" : ": " + msg));
    }
    // ffmpeg exits 0 when it cannot write the file's index at the end (a full disk: "Error
    // writing trailer ... No space left on device"): the file must be a whole MP4.
    // (MP4 and QuickTime are boxes; Matroska is EBML and not checked.)
    const bool boxes = extension_of(final_) != ".mkv";
    if (const std::string why = boxes ? mp4_incomplete(tmp_) : ""; !why.empty()) {
      std::string msg = tail_of_file(log_);
      abort_output();
      throw Error(final_, "the video was not written whole (" + why + ")" +
                              (msg.empty() ? "" : ": " + msg));
    }
    std::error_code ec;
    fs::rename(tmp_, final_, ec);
    if (ec) {
      abort_output();
      throw Error(final_, "cannot move the finished video into place: " + ec.message());
    }
    done_ = true;
  }

  int frames() const override { return frames_; }

private:
  std::string wait_child() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    if (pid_ > 0) {
      int status = 0;
      while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
      }
      pid_ = -1;
    }
    return tail_of_file(log_);
  }
  void abort_output() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      int status = 0;
      while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
      }
      pid_ = -1;
    }
    std::error_code ec;
    fs::remove(tmp_, ec);
    done_ = true;
  }

  int w_, h_;
  std::string final_, tmp_, log_;
  std::unique_ptr<ScopedTempFile> tmp_guard_, log_guard_; // removed if a signal ends us
  pid_t pid_ = -1;
  int fd_ = -1;
  int frames_ = 0;
  bool done_ = false;
  void (*old_sigpipe_)(int) = SIG_ERR;
};

class PngSink : public FrameSink {
public:
  PngSink(const OutputOptions& out, int w, int h) : w_(w), h_(h) {
    std::string path = out.path;
    while (path.size() > 1 && path.back() == '/')
      path.pop_back();
    dir_ = path;
    std::error_code ec;
    if (!fs::exists(dir_, ec)) {
      if (!fs::create_directory(dir_, ec))
        throw Error(out.path, "cannot create the folder: " + ec.message());
      created_dir_ = true;
    }
    tmp_ = (fs::path(dir_) / (".partial-" + unique_suffix())).string();
    if (!fs::create_directory(tmp_, ec)) {
      cleanup();
      throw Error(out.path, "cannot write into the folder: " + ec.message());
    }
    guard_ = std::make_unique<ScopedTempFrameFolder>(tmp_, "frame_", ".png",
                                                     created_dir_ ? dir_ : std::string());
  }
  ~PngSink() override {
    if (!done_) cleanup();
  }

  void write(const uint8_t* rgba) override {
    std::string png = encode_png(rgba, w_, h_);
    std::string name = frame_name(frames_);
    FILE* f = std::fopen((fs::path(tmp_) / name).c_str(), "wb");
    bool ok = f && std::fwrite(png.data(), 1, png.size(), f) == png.size();
    if (f) ok = (std::fclose(f) == 0) && ok;
    if (!ok) throw Error((fs::path(dir_) / name).string(), "write failed (disk full?)");
    ++frames_;
    guard_->set_count(frames_);
  }

  void finish() override {
    std::error_code ec;
    for (int i = 0; i < frames_; ++i) {
      std::string name = frame_name(i);
      fs::rename(fs::path(tmp_) / name, fs::path(dir_) / name, ec);
      if (ec)
        throw Error((fs::path(dir_) / name).string(), "cannot move into place: " + ec.message());
    }
    // Frames of an earlier, longer render would mix with these: remove them.
    for (int i = frames_;; ++i) {
      fs::path stale = fs::path(dir_) / frame_name(i);
      if (!fs::exists(stale, ec)) break;
      fs::remove(stale, ec);
    }
    fs::remove_all(tmp_, ec);
    done_ = true;
    guard_.reset(); // the frames are in place: a later signal must not touch the folder
  }

  int frames() const override { return frames_; }

  static std::string frame_name(int i) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "frame_%05d.png", i);
    return buf;
  }

private:
  void cleanup() {
    std::error_code ec;
    if (!tmp_.empty()) fs::remove_all(tmp_, ec);
    if (created_dir_) fs::remove(dir_, ec); // only when still empty
    done_ = true;
  }
  int w_, h_;
  std::string dir_, tmp_;
  bool created_dir_ = false, done_ = false;
  int frames_ = 0;
  std::unique_ptr<ScopedTempFrameFolder> guard_; // removed if a signal ends us
};

} // namespace

OutputKind output_kind(const std::string& path) {
  if (path.empty()) throw Error("render: no output path given");
  if (path.back() == '/') return OutputKind::PngFolder;
  std::error_code ec;
  std::string ext = extension_of(path);
  if (fs::is_directory(path, ec)) {
    // A folder named like a video is a mistake to report, not a place to fill with frames.
    if (is_video_ext(ext))
      throw Error(path, "is a folder; a video needs a file name (OUT_DIR/ writes PNG frames)");
    return OutputKind::PngFolder;
  }
  if (ext.empty()) return OutputKind::PngFolder;
  if (is_video_ext(ext)) return OutputKind::Video;
  throw Error(path, "unknown output type '" + ext +
                        "' (use OUT.mp4 for a video or OUT_DIR/ for PNG frames)");
}

std::string mp4_incomplete(const std::string& path) {
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return "cannot reopen it";
  std::fseek(f, 0, SEEK_END);
  const long long size = std::ftell(f);
  long long at = 0;
  bool moov = false, mdat = false;
  std::string why;
  while (at < size) {
    unsigned char h[16];
    if (std::fseek(f, long(at), SEEK_SET) != 0 || std::fread(h, 1, 8, f) != 8) {
      why = "truncated box header";
      break;
    }
    unsigned long long len = (unsigned long long)h[0] << 24 | h[1] << 16 | h[2] << 8 | h[3];
    const std::string type(reinterpret_cast<const char*>(h + 4), 4);
    if (len == 1) {
      if (std::fread(h + 8, 1, 8, f) != 8) {
        why = "truncated box header";
        break;
      }
      len = 0;
      for (int i = 8; i < 16; ++i)
        len = len << 8 | h[i];
    } else if (len == 0) {
      len = (unsigned long long)(size - at);
    }
    if (len < 8 || (long long)len > size - at) {
      why = "box '" + type + "' runs past the end";
      break;
    }
    moov = moov || type == "moov";
    mdat = mdat || type == "mdat";
    at += (long long)len;
  }
  std::fclose(f);
  if (!why.empty()) return why;
  if (!moov) return "no index (moov box)";
  if (!mdat) return "no media data";
  return "";
}

std::string find_ffmpeg(const std::string& requested) {
  std::string name = requested;
  if (name.empty()) {
    const char* e = std::getenv("TACTILE_FFMPEG");
    name = (e && *e) ? e : "ffmpeg";
  }
  auto runnable = [](const std::string& p) {
    std::error_code ec;
    return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
  };
  if (name.find('/') != std::string::npos) {
    if (runnable(name)) return name;
  } else if (const char* path = std::getenv("PATH")) {
    std::string all = path;
    size_t start = 0;
    while (start <= all.size()) {
      size_t end = all.find(':', start);
      if (end == std::string::npos) end = all.size();
      fs::path dir = end > start ? fs::path(all.substr(start, end - start)) : fs::path(".");
      std::string cand = (dir / name).string();
      if (runnable(cand)) return cand;
      start = end + 1;
    }
  }
  throw Error("render: " + name + " not found" +
              (name.find('/') == std::string::npos ? std::string(" on PATH") : std::string()) +
              " (install the ffmpeg package, or write PNG frames with --out DIR/)");
}

void check_output(const OutputOptions& out, int width, int height) {
  if (width <= 0 || height <= 0)
    throw Error("render: the size must be positive (got " + std::to_string(width) + "x" +
                std::to_string(height) + ")");
  OutputKind kind = output_kind(out.path);
  if (kind == OutputKind::Video) {
    if (width % 2 || height % 2)
      throw Error(out.path, "H.264 video (yuv420p) needs an even width and height, got " +
                                std::to_string(width) + "x" + std::to_string(height) +
                                " (use an even size, or PNG frames with --out DIR/)");
    check_writable(out.path);
    find_ffmpeg(out.ffmpeg);
    return;
  }
  std::string path = out.path;
  while (path.size() > 1 && path.back() == '/')
    path.pop_back();
  std::error_code ec;
  if (fs::exists(path, ec)) {
    if (!fs::is_directory(path, ec)) throw Error(out.path, "exists and is not a folder");
    if (::access(path.c_str(), W_OK) != 0) throw Error(out.path, "folder is not writable");
    return;
  }
  fs::path parent = fs::path(path).parent_path();
  if (parent.empty()) parent = ".";
  if (!fs::is_directory(parent, ec))
    throw Error(out.path, "parent folder " + parent.string() + " does not exist");
  if (::access(parent.c_str(), W_OK) != 0)
    throw Error(out.path, "parent folder " + parent.string() + " is not writable");
}

std::unique_ptr<FrameSink> open_sink(const OutputOptions& out, int width, int height, float fps) {
  check_output(out, width, height);
  if (output_kind(out.path) == OutputKind::Video)
    return std::make_unique<VideoSink>(out, width, height, fps);
  return std::make_unique<PngSink>(out, width, height);
}

std::string encode_png(const uint8_t* rgba, int width, int height) {
  std::string bytes;
  auto sink = [](void* ctx, void* data, int size) {
    static_cast<std::string*>(ctx)->append(static_cast<const char*>(data), size_t(size));
  };
  if (!stbi_write_png_to_func(sink, &bytes, width, height, 4, rgba, width * 4))
    throw Error("render: PNG encoding failed");
  return bytes;
}

} // namespace tactile::render
