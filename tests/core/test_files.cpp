// Output files: atomic writes, devices written in place (never replaced), two outputs written
// together or not at all, temporary files removed when a signal ends the process.
#include "engine/core/error.h"
#include "engine/core/files.h"
#include "tests/support.h"

#include <csignal>
#include <filesystem>
#include <functional>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

using namespace tactile;
namespace fs = std::filesystem;

namespace {

// Runs `child` in a forked process that it ends with a signal, and checks that the signal
// ended it (through the test framework's own handler, which ours hands on to). Catch2 sets its
// own handlers for each test case; the file guards put ours in front.
void run_until_signal(const std::function<void()>& child) {
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    child();
    ::_exit(0); // not reached
  }
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  CHECK_FALSE((WIFEXITED(status) && WEXITSTATUS(status) == 0));
}

} // namespace

TEST_CASE("a device is written in place: /dev/null takes it, /dev/full fails, both stay devices",
          "[core]") {
  write_file_atomic("/dev/null", std::string("{}\n"));
  CHECK(fs::is_character_file("/dev/null"));
  if (fs::is_character_file("/dev/full")) {
    // As root the rename of a temporary file replaced /dev/full with a regular file.
    CHECK_THROWS_WITH(write_file_atomic("/dev/full", std::string(100000, 'x')),
                      Catch::Contains("/dev/full") && Catch::Contains("write failed"));
    CHECK(fs::is_character_file("/dev/full"));
  }
  CHECK(is_special_file("/dev/null"));
  CHECK_NOTHROW(check_writable("/dev/null")); // its folder, /dev, need not be writable
  if (fs::is_symlink(fs::symlink_status("/dev/stdout")))
    CHECK(is_special_file("/dev/stdout")); // a link: written through, never renamed over
  CHECK_FALSE(is_special_file("/tmp"));
  CHECK_FALSE(is_special_file("/no/such/file"));
}

TEST_CASE("write_both leaves neither new output when the second fails, and puts back the old",
          "[core]") {
  test::TempDir dir;
  const std::string a = dir.file("motion.glb"), b = dir.file("missing/report.json");
  CHECK_THROWS_WITH(write_both(
                        a, [&] { write_file_atomic(a, std::string("glb")); },
                        [&] { write_file_atomic(b, std::string("{}")); }),
                    Catch::Contains("report.json"));
  CHECK_FALSE(fs::exists(a));
  CHECK_FALSE(fs::exists(b));
  const std::string c = dir.file("report.json");
  write_both(
      a, [&] { write_file_atomic(a, std::string("glb")); },
      [&] { write_file_atomic(c, std::string("{}")); });
  CHECK(fs::exists(a));
  CHECK(fs::exists(c));
  // A failure puts back what was at the first path before (no hidden copy left beside it).
  write_file_atomic(a, std::string("old glb"));
  CHECK_THROWS(write_both(
      a, [&] { write_file_atomic(a, std::string("new glb")); },
      [&] { write_file_atomic(b, std::string("{}")); }));
  CHECK(read_file_text(a) == "old glb");
  for (const auto& e : fs::directory_iterator(dir.path))
    CHECK(e.path().filename().string().find(".previous-") == std::string::npos);
  // Success replaces it and leaves no hidden copy either; a first write that fails keeps it.
  write_both(
      a, [&] { write_file_atomic(a, std::string("new glb")); },
      [&] { write_file_atomic(c, std::string("{}")); });
  CHECK(read_file_text(a) == "new glb");
  CHECK_THROWS(write_both(
      a, [&] { throw Error(a, "export failed"); },
      [&] { write_file_atomic(c, std::string("{}")); }));
  CHECK(read_file_text(a) == "new glb");
  for (const auto& e : fs::directory_iterator(dir.path))
    CHECK(e.path().filename().string().find(".previous-") == std::string::npos);
  // A first output that is a device is never removed.
  CHECK_THROWS(write_both(
      "/dev/null", [] { write_file_atomic("/dev/null", std::string("x")); },
      [&] { write_file_atomic(b, std::string("{}")); }));
  CHECK(fs::is_character_file("/dev/null"));
}

TEST_CASE("a temporary output is removed when SIGTERM ends the process", "[core]") {
  test::TempDir dir;
  const std::string kept = dir.file(".kept.tmp"), dropped = dir.file(".dropped.tmp");
  for (int sig : {SIGTERM, SIGHUP}) {
    write_file_atomic(kept, std::string("k"));
    write_file_atomic(dropped, std::string("d"));
    run_until_signal([&] {
      { ScopedTempFile released(kept); } // renamed or deleted by its owner: not tracked any more
      ScopedTempFile guard(dropped);
      ::kill(::getpid(), sig);
    });
    CHECK_FALSE(fs::exists(dropped));
    CHECK(fs::exists(kept));
  }
}

TEST_CASE("a folder of frames being written is removed when SIGTERM ends the process", "[core]") {
  test::TempDir dir;
  const fs::path out = dir.path / "frames", tmp = out / ".partial-1";
  const fs::path other = dir.path / "kept", other_tmp = other / ".partial-2";
  run_until_signal([&] {
    fs::create_directories(tmp);
    fs::create_directories(other_tmp);
    { // released by its owner (frames moved into place): not removed any more
      ScopedTempFrameFolder done(other_tmp.string(), "frame_", ".png", other.string());
    }
    ScopedTempFrameFolder guard(tmp.string(), "frame_", ".png", out.string());
    for (int i = 0; i < 3; ++i)
      write_file_atomic((tmp / ("frame_0000" + std::to_string(i) + ".png")).string(), "png");
    guard.set_count(2); // frame 2 still being written
    ::kill(::getpid(), SIGTERM);
  });
  CHECK_FALSE(fs::exists(tmp));
  CHECK_FALSE(fs::exists(out)); // the output folder the writer created, empty again
  CHECK(fs::exists(other_tmp));
}

TEST_CASE("a signal during write_both's second write leaves the earlier outputs", "[core]") {
  test::TempDir dir;
  const std::string a = dir.file("motion.glb"), fresh = dir.file("new.glb");
  write_file_atomic(a, std::string("old glb"));
  for (const std::string& first : {a, fresh}) {
    run_until_signal([&] {
      write_both(
          first, [&] { write_file_atomic(first, std::string("new glb")); },
          [&] { ::kill(::getpid(), SIGTERM); }); // ended while writing the report
    });
  }
  CHECK(read_file_text(a) == "old glb"); // put back
  CHECK_FALSE(fs::exists(fresh));        // no earlier file: the new one removed
  for (const auto& e : fs::directory_iterator(dir.path))
    CHECK(e.path().filename().string().find(".previous-") == std::string::npos);
}
