// Offscreen render to files: H.264 video checked with ffprobe, PNG folders, and every refusal
// (odd size, unwritable output, missing or failing ffmpeg, cancel) leaving nothing behind.
#include "engine/core/error.h"
#include "engine/render/frame_sink.h"
#include "engine/render/render_job.h"
#include "engine/render/stand_in.h"
#include "tests/render/render_test_support.h"
#include "tests/support.h"

#include <filesystem>
#include <fstream>

using namespace tactile;
using namespace tactile::render;
namespace fs = std::filesystem;

namespace {

std::vector<Track> small_scene() {
  auto fig = std::make_shared<Character>(make_test_figure(1.7f, 2000));
  auto walk = std::make_shared<Motion>(make_test_motion(fig->skeleton, 30, 30));
  auto box = std::make_shared<Character>(test::make_box_character(3));
  return {test::make_track(fig, walk, "source"), test::make_track(box, {}, "target")};
}

RenderSettings settings(const std::string& out, int w = 160, int h = 96, int frames = 6) {
  RenderSettings s;
  s.compose.width = w;
  s.compose.height = h;
  s.compose.frames = frames;
  s.output.path = out;
  s.samples = 0;
  return s;
}

// Names in a folder (hidden ones included).
std::vector<std::string> listing(const std::string& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

// Width and height from a PNG's IHDR chunk.
std::pair<int, int> png_size(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  unsigned char h[24] = {0};
  f.read(reinterpret_cast<char*>(h), 24);
  auto be = [&](int o) { return (h[o] << 24) | (h[o + 1] << 16) | (h[o + 2] << 8) | h[o + 3]; };
  return {be(16), be(20)};
}

struct NoDisplay {
  NoDisplay() { ::unsetenv("DISPLAY"); }
};

} // namespace

TEST_CASE("H.264 video: ffprobe sees the size, frame count, codec and pixel format", "[render]") {
  NoDisplay nd;
  test::TempDir d;
  std::string out = d.file("clip.mp4");
  RenderSummary sum = render_to_output(small_scene(), settings(out, 160, 96, 12));
  CHECK(sum.frames == 12);
  REQUIRE(fs::exists(out));
  CHECK(listing(d.path.string()) == std::vector<std::string>{"clip.mp4"}); // no temp file left
  std::string probe;
  int rc = test::run_command("ffprobe -v error -select_streams v:0 -count_frames -show_entries "
                             "stream=codec_name,width,height,pix_fmt,nb_read_frames -of "
                             "default=noprint_wrappers=1 '" +
                                 out + "'",
                             &probe);
  INFO(probe);
  REQUIRE(rc == 0);
  CHECK(probe.find("codec_name=h264") != std::string::npos);
  CHECK(probe.find("width=160") != std::string::npos);
  CHECK(probe.find("height=96") != std::string::npos);
  CHECK(probe.find("pix_fmt=yuv420p") != std::string::npos);
  CHECK(probe.find("nb_read_frames=12") != std::string::npos);
  CHECK(mp4_incomplete(out).empty());
  // The same file cut short (a full disk stops ffmpeg before its index, and ffmpeg exits 0):
  // the sink's check says why.
  const auto size = fs::file_size(out);
  fs::resize_file(out, size / 2);
  CHECK_FALSE(mp4_incomplete(out).empty());
}

TEST_CASE("an MP4 without its index is told from a whole one", "[render]") {
  test::TempDir d;
  auto box = [](const std::string& type, size_t payload) {
    std::string b(8 + payload, '\0');
    const size_t n = b.size();
    b[0] = char(n >> 24), b[1] = char(n >> 16), b[2] = char(n >> 8), b[3] = char(n);
    b.replace(4, 4, type);
    return b;
  };
  auto write = [&](const std::string& name, const std::string& bytes) {
    std::ofstream(d.file(name), std::ios::binary) << bytes;
    return d.file(name);
  };
  CHECK(mp4_incomplete(write("whole.mp4", box("ftyp", 16) + box("mdat", 100) + box("moov", 40)))
            .empty());
  CHECK(mp4_incomplete(write("noindex.mp4", box("ftyp", 16) + box("mdat", 100))) ==
        "no index (moov box)");
  CHECK(mp4_incomplete(write("cut.mp4", box("ftyp", 16) + box("mdat", 100).substr(0, 50)))
            .find("past the end") != std::string::npos);
  CHECK_FALSE(mp4_incomplete(write("empty.mp4", "")).empty());
  CHECK_FALSE(mp4_incomplete(d.file("none.mp4")).empty());
}

TEST_CASE("PNG folder mode writes numbered frames of the right size, atomically", "[render]") {
  NoDisplay nd;
  test::TempDir d;
  std::string dir = d.file("frames") + "/";
  RenderSummary sum =
      render_to_output(small_scene(), settings(dir, 161, 97, 4)); // odd is fine here
  CHECK(sum.frames == 4);
  auto names = listing(d.file("frames"));
  CHECK(names == std::vector<std::string>{"frame_00000.png", "frame_00001.png", "frame_00002.png",
                                          "frame_00003.png"});
  CHECK(png_size(d.file("frames/frame_00002.png")) == std::pair<int, int>{161, 97});
  // A shorter second render into the same folder replaces the frames and drops stale ones.
  render_to_output(small_scene(), settings(dir, 161, 97, 2));
  CHECK(listing(d.file("frames")) ==
        std::vector<std::string>{"frame_00000.png", "frame_00001.png"});
}

TEST_CASE("odd video sizes are refused before rendering, nothing written", "[render]") {
  test::TempDir d;
  std::string out = d.file("odd.mp4");
  CHECK_THROWS_WITH(render_to_output(small_scene(), settings(out, 161, 96)),
                    Catch::Contains("even"));
  CHECK_THROWS_WITH(render_to_output(small_scene(), settings(out, 160, 95)),
                    Catch::Contains("even"));
  CHECK(listing(d.path.string()).empty());
}

TEST_CASE("unwritable outputs are refused and nothing is left behind", "[render]") {
  test::TempDir d;
  std::string file = d.file("plain.txt");
  std::ofstream(file) << "x";
  CHECK_THROWS_AS(render_to_output(small_scene(), settings(file + "/clip.mp4")), Error);
  CHECK_THROWS_AS(render_to_output(small_scene(), settings(d.file("missing/dir/clip.mp4"))), Error);
  CHECK_THROWS_AS(render_to_output(small_scene(), settings(d.file("missing/frames/"))), Error);
  CHECK_THROWS_WITH(render_to_output(small_scene(), settings(file + "/")),
                    Catch::Contains("not a folder"));
  CHECK_THROWS_WITH(render_to_output(small_scene(), settings(d.file("clip.avi"))),
                    Catch::Contains("unknown output type"));
  // A folder named like a video: an error, not a folder filled with PNG frames.
  fs::create_directory(d.file("folder.mp4"));
  CHECK_THROWS_WITH(render_to_output(small_scene(), settings(d.file("folder.mp4"))),
                    Catch::Contains("is a folder"));
  CHECK(fs::is_empty(d.file("folder.mp4")));
  fs::remove(d.file("folder.mp4"));
  CHECK(listing(d.path.string()) == std::vector<std::string>{"plain.txt"});
}

TEST_CASE("missing or failing ffmpeg: clear error, no partial video", "[render]") {
  NoDisplay nd;
  test::TempDir d;
  RenderSettings s = settings(d.file("clip.mp4"));
  s.output.ffmpeg = d.file("no-such-ffmpeg");
  CHECK_THROWS_WITH(render_to_output(small_scene(), s), Catch::Contains("not found"));
  // An "ffmpeg" that reads a little and then fails with a message.
  std::string fake = d.file("fake-ffmpeg");
  std::ofstream(fake)
      << "#!/bin/sh\nhead -c 1000 >/dev/null\necho 'encoder exploded' >&2\nexit 3\n";
  fs::permissions(fake, fs::perms::owner_all);
  s.output.ffmpeg = fake;
  s.compose.frames = 30;
  CHECK_THROWS_WITH(render_to_output(small_scene(), s), Catch::Contains("encoder exploded"));
  CHECK(listing(d.path.string()) == std::vector<std::string>{"fake-ffmpeg"});
}

TEST_CASE("cancelling a render leaves no output", "[render]") {
  NoDisplay nd;
  test::TempDir d;
  int calls = 0;
  auto cancel_at_3 = [&](double, const std::string&) { return ++calls < 3; };
  CHECK_THROWS_AS(render_to_output(small_scene(), settings(d.file("c.mp4")), cancel_at_3),
                  Cancelled);
  calls = 0;
  CHECK_THROWS_AS(render_to_output(small_scene(), settings(d.file("frames/")), cancel_at_3),
                  Cancelled);
  CHECK(listing(d.path.string()).empty());
}
