// BVH import on small hand-written files: syntax variants, forward kinematics computed by hand,
// root and joint position conventions, units, and every bad-input case.
#include "engine/core/error.h"
#include "engine/core/kinematics.h"
#include "engine/io/bvh_import.h"
#include "engine/io/io.h"
#include "tests/support.h"

#include <fstream>
#include <random>
#include <regex>

using namespace tactile;
using tactile::test::TempDir;

namespace {

// Hips (6 channels) > Chest (X Y Z order) > End Site, Hips > Leg (Z Y X order) > End Site.
// Centimetres. The expected world positions below were worked out by hand.
const char* kTiny = R"(HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Chest
  {
    OFFSET 0 10 0
    CHANNELS 3 Xrotation Yrotation Zrotation
    End Site
    {
      OFFSET 0 5 0
    }
  }
  JOINT Leg
  {
    OFFSET 3 0 0
    CHANNELS 3 Zrotation Yrotation Xrotation
    End Site
    {
      OFFSET 0 -8 0
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.5
1 90 2 0 0 0 90 0 0 0 0 0
0 100 0 90 0 0 90 0 90 0 90 0
)";
const char* kFrame1 = "0 100 0 90 0 0 90 0 90 0 90 0\n";

std::string write(const TempDir& d, const std::string& name, const std::string& text) {
  std::string p = d.file(name);
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

Vec3 world(const Asset& a, int frame, const std::string& joint) {
  const Skeleton& s = a.character.skeleton;
  std::vector<Mat4> w;
  forward_kinematics(s, a.clips.at(0), frame, w);
  int j = s.find(joint);
  REQUIRE(j >= 0);
  return w[j].block<3, 1>(0, 3);
}

bool has_warning(const Asset& a, const std::string& part) {
  for (const auto& w : a.warnings)
    if (w.find(part) != std::string::npos) return true;
  return false;
}

/// The message of the tactile::Error that loading `text` throws ("" when none is thrown).
std::string load_error(const std::string& text, std::string* path_out = nullptr) {
  TempDir d;
  std::string p = write(d, "bad.bvh", text);
  if (path_out) *path_out = p;
  try {
    load_bvh(p);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  size_t i = s.find(from);
  REQUIRE(i != std::string::npos);
  return s.replace(i, from.size(), to);
}

} // namespace

TEST_CASE("BVH: a hand-written file gives the forward kinematics worked out by hand", "[io]") {
  TempDir d;
  LoadOptions o;
  o.bvh_scale = 0.01f;
  Asset a = load_bvh(write(d, "tiny.bvh", kTiny), o);
  const Skeleton& s = a.character.skeleton;
  REQUIRE(s.size() == 5);
  CHECK(s.names == std::vector<std::string>{"Hips", "Chest", "Chest_End", "Leg", "Leg_End"});
  CHECK(s.parents == std::vector<int>{-1, 0, 1, 0, 3});
  CHECK(s.rest[1].translation.isApprox(Vec3(0, 0.10f, 0)));
  CHECK(s.rest[1].rotation.isApprox(Quat::Identity()));
  REQUIRE(a.clips.size() == 1);
  const Motion& m = a.clips[0];
  CHECK(m.name == "tiny");
  CHECK(m.fps == 2.0f);
  CHECK(m.frames == 2);
  const float e = 1e-5f;
  // Frame 0: hips translated, chest rotated 90 degrees about X.
  CHECK((world(a, 0, "Hips") - Vec3(0.01f, 0.90f, 0.02f)).norm() < e);
  CHECK((world(a, 0, "Chest") - Vec3(0.01f, 1.00f, 0.02f)).norm() < e);
  CHECK((world(a, 0, "Chest_End") - Vec3(0.01f, 1.00f, 0.07f)).norm() < e);
  CHECK((world(a, 0, "Leg") - Vec3(0.04f, 0.90f, 0.02f)).norm() < e);
  CHECK((world(a, 0, "Leg_End") - Vec3(0.04f, 0.82f, 0.02f)).norm() < e);
  // Frame 1: hips Z 90; chest "X Y Z" = 90 0 90 is Rx(90) * Rz(90) (intrinsic, listed order);
  // the other order would put Chest_End at (-10, 100, 5) cm.
  CHECK((world(a, 1, "Hips") - Vec3(0, 1.00f, 0)).norm() < e);
  CHECK((world(a, 1, "Chest") - Vec3(-0.10f, 1.00f, 0)).norm() < e);
  CHECK((world(a, 1, "Chest_End") - Vec3(-0.10f, 0.95f, 0)).norm() < e);
  CHECK((world(a, 1, "Leg") - Vec3(0, 1.03f, 0)).norm() < e);
  CHECK((world(a, 1, "Leg_End") - Vec3(0.08f, 1.03f, 0)).norm() < e);
  CHECK(has_warning(a, "0.01 m per file unit (given)"));
}

TEST_CASE("BVH: CRLF, tabs, attached braces, names with spaces and odd spacing parse", "[io]") {
  std::string t = kTiny;
  t = std::regex_replace(t, std::regex("\n"), "\r\n");
  t = std::regex_replace(t, std::regex("  "), "\t");
  t = replace(t, "ROOT Hips\r\n{", "ROOT  Bip01 Hips {");
  t = replace(t, "Frames: 2", "Frames:2");
  t = replace(t, "Frame Time: 0.5", "Frame Time:\t\t.5");
  t = replace(t, "1 90 2", "\t+1   90.0e0   2 ");
  TempDir d;
  LoadOptions o;
  o.bvh_scale = 0.01f;
  Asset a = load_bvh(write(d, "crlf.bvh", t), o);
  CHECK(a.character.skeleton.names[0] == "Bip01 Hips");
  CHECK((world(a, 1, "Chest_End") - Vec3(-0.10f, 0.95f, 0)).norm() < 1e-5f);
  CHECK((world(a, 0, "Bip01 Hips") - Vec3(0.01f, 0.90f, 0.02f)).norm() < 1e-5f);
}

TEST_CASE("BVH: CR-only line ends (classic Mac OS) parse as LF ones", "[io]") {
  TempDir d;
  LoadOptions o;
  o.bvh_scale = 0.01f;
  const Asset lf = load_bvh(write(d, "lf.bvh", kTiny), o);
  const Asset cr =
      load_bvh(write(d, "cr.bvh", std::regex_replace(kTiny, std::regex("\n"), "\r")), o);
  REQUIRE(cr.clips[0].frames == lf.clips[0].frames);
  CHECK(cr.character.skeleton.names == lf.character.skeleton.names);
  CHECK((world(cr, 1, "Chest_End") - world(lf, 1, "Chest_End")).norm() < 1e-6f);
}

TEST_CASE("BVH: zero End Sites are dropped, duplicate names made unique", "[io]") {
  std::string t = replace(kTiny, "OFFSET 0 -8 0", "OFFSET 0 0 0");
  t = replace(t, "JOINT Leg", "JOINT Chest");
  TempDir d;
  Asset a = load_bvh(write(d, "dup.bvh", t));
  CHECK(a.character.skeleton.names ==
        std::vector<std::string>{"Hips", "Chest", "Chest_End", "Chest_2"});
  CHECK(has_warning(a, "duplicate joint name 'Chest' renamed 'Chest_2'"));
}

namespace {
// A hips joint with a leg of 85 cm and a 5 cm foot End Site, the root OFFSET at `root_y`, frame
// k with the root channels at (10 k, ys[k], 0), no rotation.
std::string leg_bvh_frames(const std::string& root_y, const std::vector<std::string>& ys) {
  std::string t = std::string(R"(HIERARCHY
ROOT Hips
{
  OFFSET 0 )") + root_y +
                  R"( 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Leg
  {
    OFFSET 0 -45 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    JOINT Shin
    {
      OFFSET 0 -40 0
      CHANNELS 3 Zrotation Xrotation Yrotation
      End Site
      {
        OFFSET 0 -5 0
      }
    }
  }
}
MOTION
Frames: )" + std::to_string(ys.size()) +
                  "\nFrame Time: 0.0333333\n";
  for (size_t k = 0; k < ys.size(); ++k)
    t += std::to_string(10 * k) + " " + ys[k] + " 0 0 0 0 0 0 0 0 0 0\n";
  return t;
}

// Two frames: the root at (0, y0, 0) and (10, y1, 0).
std::string leg_bvh(const std::string& root_y, const std::string& y0, const std::string& y1) {
  return leg_bvh_frames(root_y, {y0, y1});
}
} // namespace

TEST_CASE("BVH: root position convention is chosen by where the feet land", "[io]") {
  // Hips 90 cm above the floor in the OFFSET.
  auto file = [](const std::string& y) { return leg_bvh("90", y, y); };
  LoadOptions o;
  o.bvh_scale = 0.01f;
  TempDir d;
  {
    // Small channel values: they add to the OFFSET (the CC_Base convention).
    Asset a = load_bvh(write(d, "rel.bvh", file("1.5")), o);
    CHECK(has_warning(a, "OFFSET + channels assumed"));
    CHECK(world(a, 1, "Hips").isApprox(Vec3(0.10f, 0.915f, 0), 1e-5f));
    CHECK(world(a, 0, "Shin_End").y() == Approx(0.015).margin(1e-5));
    CHECK(a.clips[0].fps == 30.0f);
  }
  {
    // Channels near the OFFSET: absolute positions (the Blender convention).
    Asset a = load_bvh(write(d, "abs.bvh", file("91.5")), o);
    CHECK(has_warning(a, "absolute channels assumed"));
    CHECK(world(a, 1, "Hips").isApprox(Vec3(0.10f, 0.915f, 0), 1e-5f));
    CHECK(a.character.skeleton.rest[0].translation.isApprox(Vec3(0, 0.90f, 0)));
  }
}

TEST_CASE("BVH: a zero root OFFSET gets the rest height of the clip's floor", "[io]") {
  // The cgspeed convention: ROOT OFFSET 0, the hips' height only in the channels.
  auto file = [](const std::string& y0, const std::string& y1) { return leg_bvh("0", y0, y1); };
  LoadOptions o;
  o.bvh_scale = 0.01f;
  TempDir d;
  {
    // Standing on y = 0 with the hips at 92 cm, then 100 cm: the rest pose stands on that floor
    // (its foot End Site on the clip's lowest joint, 2 cm up), the motion is unchanged.
    Asset a = load_bvh(write(d, "cgspeed.bvh", file("92", "100")), o);
    CHECK(has_warning(a, "BVH rest pose: the root OFFSET is zero"));
    CHECK(a.character.skeleton.rest[0].translation.isApprox(Vec3(0, 0.92f, 0), 1e-5f));
    CHECK(world(a, 0, "Hips").isApprox(Vec3(0, 0.92f, 0), 1e-5f));
    CHECK(world(a, 1, "Hips").isApprox(Vec3(0.10f, 1.0f, 0), 1e-5f));
    const std::vector<Mat4> rest = a.character.skeleton.rest_world();
    CHECK(rest[size_t(a.character.skeleton.find("Shin_End"))](1, 3) == Approx(0.02).margin(1e-5));
  }
  {
    // A clip whose floor is a leg length below the hips' origin already agrees with the rest
    // pose: nothing moves, no warning.
    Asset a = load_bvh(write(d, "origin.bvh", file("0", "3")), o);
    CHECK_FALSE(has_warning(a, "BVH rest pose"));
    CHECK(a.character.skeleton.rest[0].translation.norm() == 0.0f);
  }
}

TEST_CASE("BVH: a few glitched frames do not set the clip's floor", "[io]") {
  // 40 frames standing with the hips at 92 cm (the foot End Site 2 cm up), frame 1 dipping
  // 30 cm under that floor: the rest pose stands on the floor of the other frames.
  std::vector<std::string> ys(40, "92");
  ys[1] = "62";
  LoadOptions o;
  o.bvh_scale = 0.01f;
  TempDir d;
  Asset a = load_bvh(write(d, "glitch.bvh", leg_bvh_frames("0", ys)), o);
  CHECK(has_warning(a, "BVH rest pose: the root OFFSET is zero"));
  CHECK(a.character.skeleton.rest[0].translation.isApprox(Vec3(0, 0.92f, 0), 1e-5f));
  CHECK(world(a, 1, "Hips").isApprox(Vec3(0.10f, 0.62f, 0), 1e-5f)); // the motion is unchanged
  // Under 20 frames every frame counts: the same glitch in 10 frames sets the floor.
  ys.resize(10);
  Asset b = load_bvh(write(d, "short.bvh", leg_bvh_frames("0", ys)), o);
  CHECK(b.character.skeleton.rest[0].translation.isApprox(Vec3(0, 0.62f, 0), 1e-5f));
}

TEST_CASE("BVH: position channels on a non-root joint, partial and in any order", "[io]") {
  const std::string t = R"(HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 3 Yposition Xrotation Xposition
  JOINT Arm
  {
    OFFSET 0 20 0
    CHANNELS 6 Zrotation Yposition Xrotation Zposition Yrotation Xposition
    End Site
    {
      OFFSET 0 10 0
    }
  }
}
MOTION
Frames: 1
Frame Time: 0.01
100 0 5 0 21 0 1 0 0
)";
  TempDir d;
  LoadOptions o;
  o.bvh_scale = 0.01f;
  Asset a = load_bvh(write(d, "pos.bvh", t), o);
  // Hips: Yposition 100, Xposition 5. Arm channels (21 near the OFFSET 20): absolute (0, 21, 1).
  CHECK(world(a, 0, "Hips").isApprox(Vec3(0.05f, 1.00f, 0), 1e-5f));
  CHECK(world(a, 0, "Arm").isApprox(Vec3(0.05f, 1.21f, 0.01f), 1e-5f));
  CHECK(world(a, 0, "Arm_End").isApprox(Vec3(0.05f, 1.31f, 0.01f), 1e-5f));
}

TEST_CASE("BVH: units are guessed from the figure's height", "[io]") {
  // A 1.7 m-ish figure: 170 units tall in cm, 67 in inches, 30 in CMU units, 1.7 in metres.
  auto file = [](double h) {
    char b[1024];
    std::snprintf(b, sizeof b, R"(HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Head
  {
    OFFSET 0 %g 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 %g 0
    }
  }
  JOINT Leg
  {
    OFFSET 0 %g 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 %g 0
    }
  }
}
MOTION
Frames: 1
Frame Time: 0.01
0 %g 0 0 0 0 0 0 0 0 0 0
)",
                  0.45 * h, 0.05 * h, -0.45 * h, -0.05 * h, 0.5 * h);
    return std::string(b);
  };
  struct Case {
    double h;
    const char* unit;
    float scale;
  } cases[] = {{1700, "millimetres", 0.001f},
               {170, "centimetres", 0.01f},
               {67, "inches", 0.0254f},
               {30, "CMU units", 0.05644f},
               {1.7, "metres", 1.0f}};
  TempDir d;
  for (const Case& c : cases) {
    INFO(c.unit);
    Asset a = load_bvh(write(d, "u.bvh", file(c.h)));
    CHECK(has_warning(a, std::string(c.unit) + " assumed"));
    CHECK(a.character.skeleton.rest[1].translation.y() ==
          Approx(0.45 * c.h * c.scale).epsilon(1e-3));
  }
  // The option wins over the heuristic.
  LoadOptions o;
  o.bvh_scale = 0.5f;
  Asset a = load_bvh(write(d, "u.bvh", file(170)), o);
  CHECK(a.character.skeleton.rest[1].translation.y() == Approx(0.45 * 170 * 0.5));
}

TEST_CASE("BVH: a T-pose first frame is kept and reported", "[io]") {
  const std::string t = R"(HIERARCHY
ROOT Hips
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT LArm
  {
    OFFSET 10 50 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 70 0 0
    }
  }
  JOINT RArm
  {
    OFFSET -10 50 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET -70 0 0
    }
  }
  JOINT Leg
  {
    OFFSET 0 -90 0
    CHANNELS 3 Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 0 0
    }
  }
}
MOTION
Frames: 3
Frame Time: 0.01
0 90 0 0 0 0 0 0 0 0 0 0 0 0 0
0 90 0 0 0 0 -80 0 0 80 0 0 0 0 0
0 90 0 0 0 0 -80 0 0 80 0 0 0 0 0
)";
  TempDir d;
  Asset a = load_bvh(write(d, "tpose.bvh", t));
  CHECK(a.clips[0].frames == 3);
  CHECK(has_warning(a, "frame 0 looks like a T-pose"));
  // Arms down from frame 0 on: no warning.
  std::string down =
      replace(t, "0 90 0 0 0 0 0 0 0 0 0 0 0 0 0", "0 90 0 0 0 0 -80 0 0 80 0 0 0 0 0");
  CHECK_FALSE(has_warning(load_bvh(write(d, "down.bvh", down)), "T-pose"));
}

TEST_CASE("BVH: bad input gives one clear error naming the file and the problem", "[io]") {
  const std::string good = kTiny;
  struct Case {
    const char* what;
    std::string text;
    const char* expect; // a regular expression the message must match
  } cases[] = {
      {"empty", "", "empty file"},
      {"not BVH", "hello world", "not a BVH file"},
      {"hierarchy cut", good.substr(0, good.find("JOINT Leg")), "file ends inside joint 'Hips'"},
      {"cut in OFFSET", good.substr(0, good.find("OFFSET 3 0 0") + 9),
       "file ends while reading OFFSET"},
      {"missing brace", replace(good, "    }\n  }\n  JOINT Leg", "    }\n  JOINT Leg"),
       "line 24: MOTION reached inside joint 'Hips': 1 unclosed"},
      {"extra brace", replace(good, "MOTION", "}\nMOTION"), "line 25: unexpected '\\}'"},
      {"unknown channel",
       replace(good, "3 Xrotation Yrotation Zrotation", "3 Xrotation Wrotation Zrotation"),
       "line 9: unknown channel 'Wrotation' in joint 'Chest'"},
      {"channel count", replace(good, "CHANNELS 3 Xrotation", "CHANNELS x Xrotation"),
       "line 9: CHANNELS count 'x'"},
      {"bad offset", replace(good, "OFFSET 3 0 0", "OFFSET 3 abc 0"),
       "line 17: OFFSET: 'abc' is not a number"},
      {"nan offset", replace(good, "OFFSET 3 0 0", "OFFSET 3 nan 0"),
       "line 17: OFFSET: value 'nan' is not finite"},
      {"zero frames", replace(good, "Frames: 2", "Frames: 0"),
       "line 26: the motion has zero frames"},
      {"negative frames", replace(good, "Frames: 2", "Frames: -3"), "out of range"},
      {"no frame count", replace(good, "Frames: 2", "Frames: many"),
       "'many' is not a whole number"},
      {"bad frame time", replace(good, "Frame Time: 0.5", "Frame Time: 0"),
       "Frame Time must be positive"},
      {"tiny frame time", replace(good, "Frame Time: 0.5", "Frame Time: 1e-30"),
       "Frame Time 1e-30 s is over 10000 frames per second"},
      {"fewer frames", replace(good, "Frames: 2", "Frames: 3"),
       "file ends after 2 of the 3 frames"},
      {"short line", replace(good, kFrame1, "0 100 0 90 0 0 90 0 90 0\n"),
       "line 29: frame 1 has 10 values, expected 12 \\(short frame line"},
      {"long line", replace(good, kFrame1, "0 100 0 90 0 0 90 0 90 0 90 0 7 7\n"),
       "line 29: frame 1 has 14 values, expected 12"},
      {"cut frame line", good.substr(0, good.size() - 10),
       "line 29: frame 1 has [0-9]+ values, expected 12 \\(short"},
      {"non-numeric value", replace(good, "1 90 2", "1 ninety 2"),
       "line 28: 'ninety' is not a number \\(frame 0, Yposition of joint 'Hips'\\)"},
      {"nan value", replace(good, "1 90 2", "1 90 nan"),
       "line 28: value 'nan' is not finite \\(frame 0, Zposition"},
      {"inf value", replace(good, kFrame1, "0 100 0 90 0 0 90 0 90 0 inf 0\n"),
       "line 29: value 'inf' is not finite \\(frame 1, Yrotation of joint 'Leg'\\)"},
      {"no MOTION", good.substr(0, good.find("MOTION")), "file ends before MOTION"},
      {"no frames header", good.substr(0, good.find("Frames")), "file ends before 'Frames:'"},
      {"no channels",
       std::regex_replace(
           std::regex_replace(good, std::regex("CHANNELS 6 [A-Za-z ]+"), "CHANNELS 0"),
           std::regex("CHANNELS 3 [A-Za-z ]+"), "CHANNELS 0"),
       "no joint has CHANNELS"},
      {"duplicate channel",
       replace(good, "3 Xrotation Yrotation Zrotation", "3 Xrotation Xrotation Zrotation"),
       "channel 'Xrotation' listed twice"},
  };
  for (const Case& c : cases) {
    INFO(c.what);
    std::string path;
    std::string msg = load_error(c.text, &path);
    INFO(msg);
    REQUIRE(!msg.empty());
    CHECK(msg.rfind(path + ": ", 0) == 0); // "FILE: PROBLEM"
    CHECK(std::regex_search(msg, std::regex(c.expect)));
  }
}

TEST_CASE("BVH: a missing file is an error naming it", "[io]") {
  TempDir d;
  std::string p = d.file("nope.bvh");
  try {
    load_bvh(p);
    FAIL("no error");
  } catch (const Error& e) {
    CHECK(std::string(e.what()) == p + ": file not found");
  }
}

TEST_CASE("BVH: extra lines after the last frame are ignored with a warning", "[io]") {
  TempDir d;
  std::string t = std::string(kTiny) + "\n0 0 0 0 0 0 0 0 0 0 0 0\n\n";
  Asset a = load_bvh(write(d, "extra.bvh", t));
  CHECK(a.clips[0].frames == 2);
  CHECK(has_warning(a, "1 line(s) after the 2 frames"));
}

TEST_CASE("BVH: every truncation and random corruption is an error or a load, never a crash",
          "[io]") {
  const std::string good = kTiny;
  int errors = 0, loads = 0;
  auto attempt = [&](const std::string& text) {
    try {
      Asset a = load_bvh_text(text, "mem.bvh");
      a.clips.at(0).validate(a.character.skeleton);
      ++loads;
    } catch (const Error& e) {
      CHECK(std::string(e.what()).rfind("mem.bvh: ", 0) == 0);
      ++errors;
    }
  };
  for (size_t n = 0; n <= good.size(); ++n)
    attempt(good.substr(0, n));
  std::mt19937 rng(3);
  const std::string alphabet = "0123456789 .-+e\n\r\t{}:abcXYZnaninf";
  for (int k = 0; k < 3000; ++k) {
    std::string t = good;
    int edits = 1 + int(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      size_t at = rng() % t.size();
      switch (rng() % 3) {
      case 0:
        t[at] = alphabet[rng() % alphabet.size()];
        break;
      case 1:
        t.erase(at, 1 + rng() % 8);
        break;
      default:
        t.insert(at, 1, alphabet[rng() % alphabet.size()]);
        break;
      }
    }
    attempt(t);
  }
  CHECK(errors > 1000);
  CHECK(loads > 10); // the full file and harmless edits (digits changed, extra spaces) load
}
