#include "engine/io/bvh_parse.h"

#include "engine/core/error.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace tactile::bvh {
namespace {

constexpr int kMaxDepth = 1000;
constexpr long long kMaxFrames = 100'000'000;

bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
}
bool is_blank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
}

std::string quoted(std::string_view w) {
  std::string s(w.substr(0, 40));
  if (w.size() > 40) s += "...";
  return "'" + s + "'";
}

/// Parses a whole token as a double (a leading '+' is allowed). False when it is not a number.
bool to_double(std::string_view w, double& out) {
  const char* b = w.data();
  const char* e = b + w.size();
  if (b < e && *b == '+') ++b;
  if (b == e) return false;
  auto r = std::from_chars(b, e, out);
  return r.ec == std::errc() && r.ptr == e;
}

class Parser {
public:
  Parser(std::string_view text, const std::string& file)
      : p_(text.data()), end_(text.data() + text.size()), file_(file) {
    if (text.size() >= 3 && std::memcmp(p_, "\xEF\xBB\xBF", 3) == 0) p_ += 3; // UTF-8 BOM
  }

  File run() {
    std::string_view w = word();
    if (w.empty()) fail_here("empty file (expected HIERARCHY)");
    if (w != "HIERARCHY") fail("not a BVH file: expected HIERARCHY, found " + quoted(w));
    for (;;) {
      w = word();
      if (w.empty()) fail_here("file ends before MOTION (truncated hierarchy?)");
      if (w == "ROOT") {
        joint(-1, false, 0);
      } else if (w == "MOTION") {
        break;
      } else if (w == "}") {
        fail("unexpected '}' (braces unbalanced)");
      } else {
        fail("expected ROOT or MOTION, found " + quoted(w));
      }
    }
    if (out_.joints.empty()) fail("MOTION before any ROOT: the file has no joints");
    if (out_.channel_count == 0) fail("no joint has CHANNELS: the file holds no motion");
    motion();
    return std::move(out_);
  }

private:
  const char* p_;
  const char* end_;
  const std::string& file_;
  int line_ = 1;      ///< line of the read position
  int word_line_ = 1; ///< line of the last word returned
  File out_;

  [[noreturn]] void fail(const std::string& problem) const {
    throw Error(file_, "line " + std::to_string(word_line_) + ": " + problem);
  }
  [[noreturn]] void fail_here(const std::string& problem) const { throw Error(file_, problem); }

  void skip_space() {
    while (p_ < end_ && is_space(*p_)) {
      if (*p_ == '\n') ++line_;
      ++p_;
    }
  }

  /// Next word; "{" and "}" are words of their own and a word ends after a ':'.
  /// Empty at the end of the text.
  std::string_view word() {
    skip_space();
    word_line_ = line_;
    if (p_ == end_) return {};
    const char* b = p_;
    if (*p_ == '{' || *p_ == '}') return {p_++, 1};
    while (p_ < end_ && !is_space(*p_) && *p_ != '{' && *p_ != '}') {
      if (*p_++ == ':') break;
    }
    return {b, size_t(p_ - b)};
  }

  /// The rest of the current line (up to a '{'), trimmed: joint names may contain spaces.
  std::string_view rest_of_line() {
    while (p_ < end_ && is_blank(*p_))
      ++p_;
    word_line_ = line_;
    const char* b = p_;
    while (p_ < end_ && *p_ != '\n' && *p_ != '{')
      ++p_;
    const char* e = p_;
    while (e > b && is_space(e[-1]))
      --e;
    return {b, size_t(e - b)};
  }

  double number(const char* what) {
    std::string_view w = word();
    if (w.empty()) fail_here(std::string("file ends while reading ") + what + " (truncated?)");
    double v;
    if (!to_double(w, v)) fail(std::string(what) + ": " + quoted(w) + " is not a number");
    if (!std::isfinite(v)) fail(std::string(what) + ": value " + quoted(w) + " is not finite");
    return v;
  }

  static bool channel_of(std::string_view w, Channel& c) {
    static const char* names[] = {"Xposition", "Yposition", "Zposition",
                                  "Xrotation", "Yrotation", "Zrotation"};
    for (int i = 0; i < 6; ++i)
      if (w == names[i]) {
        c = static_cast<Channel>(i);
        return true;
      }
    return false;
  }

  void joint(int parent, bool end_site, int depth) {
    if (depth > kMaxDepth) fail("hierarchy nested deeper than 1000 joints");
    Joint j;
    j.parent = parent;
    j.end_site = end_site;
    j.line = word_line_;
    if (!end_site) {
      j.name = std::string(rest_of_line());
      if (j.name.empty()) fail("joint without a name");
    }
    const std::string label =
        end_site ? "End Site of '" + out_.joints[parent].name + "'" : "joint '" + j.name + "'";
    std::string_view w = word();
    if (w != "{") {
      if (w.empty()) fail_here("file ends at " + label + " (truncated hierarchy?)");
      fail("expected '{' after " + label + ", found " + quoted(w));
    }
    const int index = int(out_.joints.size());
    out_.joints.push_back(std::move(j));
    bool have_offset = false, have_channels = false;
    for (;;) {
      w = word();
      if (w.empty())
        fail_here("file ends inside " + label + " (truncated hierarchy or missing '}')");
      if (w == "}") break;
      if (w == "OFFSET") {
        if (have_offset) fail(label + " has two OFFSETs");
        Eigen::Vector3d o;
        for (int k = 0; k < 3; ++k)
          o[k] = number("OFFSET");
        out_.joints[index].offset = o;
        have_offset = true;
      } else if (w == "CHANNELS") {
        if (end_site) fail("CHANNELS inside an End Site");
        if (have_channels) fail(label + " has two CHANNELS lines");
        have_channels = true;
        std::string_view nw = word();
        int n = -1;
        auto r = std::from_chars(nw.data(), nw.data() + nw.size(), n);
        if (nw.empty() || r.ec != std::errc() || r.ptr != nw.data() + nw.size() || n < 0 || n > 6)
          fail("CHANNELS count " + quoted(nw) + " of " + label + " is not a number from 0 to 6");
        auto& ch = out_.joints[index].channels;
        out_.joints[index].first_channel = out_.channel_count;
        for (int k = 0; k < n; ++k) {
          std::string_view cw = word();
          if (cw.empty()) fail_here("file ends inside the CHANNELS of " + label + " (truncated?)");
          Channel c;
          if (!channel_of(cw, c))
            fail("unknown channel " + quoted(cw) + " in " + label +
                 " (expected Xposition, Yposition, Zposition, Xrotation, Yrotation or Zrotation;"
                 " or CHANNELS " +
                 std::to_string(n) + " lists fewer names)");
          for (Channel d : ch)
            if (d == c) fail("channel " + quoted(cw) + " listed twice in " + label);
          ch.push_back(c);
        }
        out_.channel_count += n;
      } else if (w == "JOINT") {
        if (end_site) fail("JOINT inside an End Site");
        joint(index, false, depth + 1);
      } else if (w == "End") {
        if (end_site) fail("End Site inside an End Site");
        std::string_view site = word();
        if (site != "Site" && site != "site") fail("expected 'Site' after 'End' in " + label);
        joint(index, true, depth + 1);
      } else if (w == "MOTION") {
        fail("MOTION reached inside " + label + ": " + std::to_string(depth + 1) +
             " unclosed '{' (braces unbalanced or hierarchy truncated)");
      } else if (w == "ROOT") {
        fail("ROOT inside " + label + " (missing '}'?)");
      } else {
        fail("unexpected " + quoted(w) + " in " + label);
      }
    }
    if (!have_offset) fail(label + " has no OFFSET");
  }

  /// Reads "Frames:" / "Frame Time:" headers, accepting "Frames :" as two words.
  void header_key(std::string_view key) {
    std::string_view w = word();
    if (w.empty()) fail_here("file ends before '" + std::string(key) + "' (truncated?)");
    if (w.size() + 1 == key.size() && key.substr(0, w.size()) == w) {
      if (word() != ":") fail("expected '" + std::string(key) + "'");
    } else if (w != key) {
      fail("expected '" + std::string(key) + "', found " + quoted(w));
    }
  }

  std::string column_label(int column) const {
    for (const Joint& j : out_.joints)
      if (column >= j.first_channel && column < j.first_channel + int(j.channels.size()))
        return std::string(channel_name(j.channels[column - j.first_channel])) + " of joint '" +
               j.name + "'";
    return "column " + std::to_string(column + 1);
  }

  void motion() {
    header_key("Frames:");
    std::string_view w = word();
    if (w.empty()) fail_here("file ends after 'Frames:' (truncated?)");
    long long n = -1;
    auto r = std::from_chars(w.data(), w.data() + w.size(), n);
    if (r.ec != std::errc() || r.ptr != w.data() + w.size())
      fail("frame count " + quoted(w) + " is not a whole number");
    if (n == 0) fail("the motion has zero frames");
    if (n < 0 || n > kMaxFrames) fail("frame count " + quoted(w) + " is out of range");
    out_.frames = int(n);
    if (word() != "Frame") fail("expected 'Frame Time:' after the frame count");
    header_key("Time:");
    double dt = number("Frame Time");
    if (!(dt > 0)) fail("Frame Time must be positive");
    if (dt < 1e-4) { // written back as 0.00000000 and refused: no capture runs this fast
      char got[32];
      std::snprintf(got, sizeof got, "%g", dt);
      fail(std::string("Frame Time ") + got + " s is over 10000 frames per second");
    }
    out_.frame_time = dt;
    // The rest of this line must be empty.
    while (p_ < end_ && is_blank(*p_))
      ++p_;
    if (p_ < end_ && *p_ != '\n') {
      word_line_ = line_;
      fail("unexpected text after the Frame Time");
    }
    frames();
  }

  void frames() {
    const int columns = out_.channel_count;
    const size_t want = size_t(out_.frames) * size_t(columns);
    // Each value needs at least two bytes: never reserve more than the text can hold.
    out_.values.reserve(std::min(want, size_t(end_ - p_) / 2 + size_t(columns)));
    int frame = 0;
    while (frame < out_.frames) {
      if (p_ < end_ && *p_ == '\n') ++p_, ++line_;
      if (p_ >= end_) {
        fail_here("file ends after " + std::to_string(frame) + " of the " +
                  std::to_string(out_.frames) + " frames given by 'Frames:' (truncated?)");
      }
      word_line_ = line_;
      int count = 0;
      for (;;) {
        while (p_ < end_ && is_blank(*p_))
          ++p_;
        if (p_ >= end_ || *p_ == '\n') break;
        const char* b = p_;
        while (p_ < end_ && !is_space(*p_))
          ++p_;
        std::string_view tok(b, size_t(p_ - b));
        if (count >= columns) {
          // Count the rest for the message.
          int extra = 1;
          for (;;) {
            while (p_ < end_ && is_blank(*p_))
              ++p_;
            if (p_ >= end_ || *p_ == '\n') break;
            while (p_ < end_ && !is_space(*p_))
              ++p_;
            ++extra;
          }
          fail("frame " + std::to_string(frame) + " has " + std::to_string(columns + extra) +
               " values, expected " + std::to_string(columns));
        }
        double v;
        if (!to_double(tok, v))
          fail(quoted(tok) + " is not a number (frame " + std::to_string(frame) + ", " +
               column_label(count) + ")");
        if (!std::isfinite(v))
          fail("value " + quoted(tok) + " is not finite (frame " + std::to_string(frame) + ", " +
               column_label(count) + ")");
        out_.values.push_back(v);
        ++count;
      }
      if (count == 0) continue; // blank line
      if (count < columns)
        fail("frame " + std::to_string(frame) + " has " + std::to_string(count) +
             " values, expected " + std::to_string(columns) + " (short frame line: truncated?)");
      ++frame;
    }
    // Anything after the last frame is ignored, but said.
    int extra_lines = 0;
    while (p_ < end_) {
      while (p_ < end_ && is_blank(*p_))
        ++p_;
      if (p_ < end_ && *p_ != '\n') {
        ++extra_lines;
        while (p_ < end_ && *p_ != '\n')
          ++p_;
      }
      if (p_ < end_) ++p_;
    }
    if (extra_lines > 0)
      out_.warnings.push_back(std::to_string(extra_lines) + " line(s) after the " +
                              std::to_string(out_.frames) +
                              " frames given by 'Frames:' were ignored");
  }
};

} // namespace

const char* channel_name(Channel c) {
  static const char* names[] = {"Xposition", "Yposition", "Zposition",
                                "Xrotation", "Yrotation", "Zrotation"};
  return names[static_cast<int>(c)];
}

File parse(std::string_view text, const std::string& file) {
  // A lone CR (classic Mac OS line ends, or a mix) ends a line as LF does.
  bool lone_cr = false;
  for (size_t i = 0; i < text.size() && !lone_cr; ++i)
    lone_cr = text[i] == '\r' && (i + 1 == text.size() || text[i + 1] != '\n');
  if (!lone_cr) return Parser(text, file).run();
  std::string lf(text);
  for (size_t i = 0; i < lf.size(); ++i)
    if (lf[i] == '\r' && (i + 1 == lf.size() || lf[i + 1] != '\n')) lf[i] = '\n';
  return Parser(lf, file).run();
}

} // namespace tactile::bvh
