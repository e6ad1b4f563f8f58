#include "app/train_plot.h"

#include "engine/core/error.h"
#include "engine/core/files.h"

#include <stb_image_write.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>

namespace tactile::cli {
namespace {

// 5x7 glyphs: 7 rows, bit 4 = leftmost column.
using Glyph = std::array<unsigned char, 7>;
const std::map<char, Glyph>& font() {
  static const std::map<char, Glyph> f = {
      {'0', {0x0e, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0e}},
      {'1', {0x04, 0x0c, 0x04, 0x04, 0x04, 0x04, 0x0e}},
      {'2', {0x0e, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1f}},
      {'3', {0x1f, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0e}},
      {'4', {0x02, 0x06, 0x0a, 0x12, 0x1f, 0x02, 0x02}},
      {'5', {0x1f, 0x10, 0x1e, 0x01, 0x01, 0x11, 0x0e}},
      {'6', {0x06, 0x08, 0x10, 0x1e, 0x11, 0x11, 0x0e}},
      {'7', {0x1f, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
      {'8', {0x0e, 0x11, 0x11, 0x0e, 0x11, 0x11, 0x0e}},
      {'9', {0x0e, 0x11, 0x11, 0x0f, 0x01, 0x02, 0x0c}},
      {'.', {0x00, 0x00, 0x00, 0x00, 0x00, 0x0c, 0x0c}},
      {'-', {0x00, 0x00, 0x00, 0x1f, 0x00, 0x00, 0x00}},
      {'+', {0x00, 0x04, 0x04, 0x1f, 0x04, 0x04, 0x00}},
      {' ', {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00}},
      {':', {0x00, 0x0c, 0x0c, 0x00, 0x0c, 0x0c, 0x00}},
      {'/', {0x00, 0x01, 0x02, 0x04, 0x08, 0x10, 0x00}},
      {'_', {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1f}},
      {'=', {0x00, 0x00, 0x1f, 0x00, 0x1f, 0x00, 0x00}},
      {'a', {0x00, 0x00, 0x0e, 0x01, 0x0f, 0x11, 0x0f}},
      {'b', {0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x1e}},
      {'c', {0x00, 0x00, 0x0e, 0x10, 0x10, 0x11, 0x0e}},
      {'d', {0x01, 0x01, 0x0d, 0x13, 0x11, 0x11, 0x0f}},
      {'e', {0x00, 0x00, 0x0e, 0x11, 0x1f, 0x10, 0x0e}},
      {'f', {0x06, 0x09, 0x08, 0x1c, 0x08, 0x08, 0x08}},
      {'g', {0x00, 0x0f, 0x11, 0x11, 0x0f, 0x01, 0x0e}},
      {'h', {0x10, 0x10, 0x16, 0x19, 0x11, 0x11, 0x11}},
      {'i', {0x04, 0x00, 0x0c, 0x04, 0x04, 0x04, 0x0e}},
      {'j', {0x02, 0x00, 0x06, 0x02, 0x02, 0x12, 0x0c}},
      {'k', {0x10, 0x10, 0x12, 0x14, 0x18, 0x14, 0x12}},
      {'l', {0x0c, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0e}},
      {'m', {0x00, 0x00, 0x1a, 0x15, 0x15, 0x11, 0x11}},
      {'n', {0x00, 0x00, 0x16, 0x19, 0x11, 0x11, 0x11}},
      {'o', {0x00, 0x00, 0x0e, 0x11, 0x11, 0x11, 0x0e}},
      {'p', {0x00, 0x00, 0x1e, 0x11, 0x1e, 0x10, 0x10}},
      {'q', {0x00, 0x00, 0x0d, 0x13, 0x0f, 0x01, 0x01}},
      {'r', {0x00, 0x00, 0x16, 0x19, 0x10, 0x10, 0x10}},
      {'s', {0x00, 0x00, 0x0f, 0x10, 0x0e, 0x01, 0x1e}},
      {'t', {0x08, 0x08, 0x1c, 0x08, 0x08, 0x09, 0x06}},
      {'u', {0x00, 0x00, 0x11, 0x11, 0x11, 0x13, 0x0d}},
      {'v', {0x00, 0x00, 0x11, 0x11, 0x11, 0x0a, 0x04}},
      {'w', {0x00, 0x00, 0x11, 0x11, 0x15, 0x15, 0x0a}},
      {'x', {0x00, 0x00, 0x11, 0x0a, 0x04, 0x0a, 0x11}},
      {'y', {0x00, 0x00, 0x11, 0x11, 0x0f, 0x01, 0x0e}},
      {'z', {0x00, 0x00, 0x1f, 0x02, 0x04, 0x08, 0x1f}},

  };
  return f;
}

struct Image {
  int w, h;
  std::vector<unsigned char> rgb;
  Image(int w_, int h_) : w(w_), h(h_), rgb(size_t(w_) * h_ * 3, 255) {}
  void set(int x, int y, std::array<unsigned char, 3> c) {
    if (x < 0 || y < 0 || x >= w || y >= h) return;
    unsigned char* p = &rgb[(size_t(y) * w + x) * 3];
    p[0] = c[0], p[1] = c[1], p[2] = c[2];
  }
  void line(double x0, double y0, double x1, double y1, std::array<unsigned char, 3> c, int width) {
    int n = int(std::max(std::abs(x1 - x0), std::abs(y1 - y0))) + 1;
    for (int i = 0; i <= n; ++i) {
      double t = double(i) / n;
      int x = int(std::lround(x0 + t * (x1 - x0))), y = int(std::lround(y0 + t * (y1 - y0)));
      for (int dx = -(width / 2); dx <= width / 2; ++dx)
        for (int dy = -(width / 2); dy <= width / 2; ++dy)
          set(x + dx, y + dy, c);
    }
  }
  void text(int x, int y, const std::string& s, std::array<unsigned char, 3> c, int scale = 2) {
    for (char ch : s) {
      auto it = font().find(char(std::tolower(static_cast<unsigned char>(ch))));
      if (it != font().end())
        for (int r = 0; r < 7; ++r)
          for (int col = 0; col < 5; ++col)
            if (it->second[r] & (0x10 >> col))
              for (int a = 0; a < scale; ++a)
                for (int b = 0; b < scale; ++b)
                  set(x + col * scale + a, y + r * scale + b, c);
      x += 6 * scale;
    }
  }
};

void append(void* ctx, void* data, int size) {
  auto* out = static_cast<std::string*>(ctx);
  out->append(static_cast<const char*>(data), size_t(size));
}

} // namespace

void write_loss_plot(const std::string& path, const std::vector<TrainLogEntry>& history) {
  const int W = 960, H = 540, left = 90, right = 220, top = 30, bottom = 60;
  Image img(W, H);
  using Color = std::array<unsigned char, 3>;
  struct Series {
    const char* name;
    Color color;
    double TrainLogEntry::*field;
  };
  const Series series[] = {{"loss", {0, 0, 0}, &TrainLogEntry::loss},
                           {"j2j", {220, 40, 40}, &TrainLogEntry::j2j},
                           {"int", {240, 140, 0}, &TrainLogEntry::penetration},
                           {"foot", {40, 160, 60}, &TrainLogEntry::foot},
                           {"rotation", {40, 80, 220}, &TrainLogEntry::weak_rotation},
                           {"root", {150, 60, 190}, &TrainLogEntry::weak_root},
                           {"ee", {0, 170, 190}, &TrainLogEntry::ee}};
  double lo = 1e300, hi = -1e300;
  int max_step = 1;
  for (const auto& e : history) {
    max_step = std::max(max_step, e.step);
    for (const Series& s : series) {
      double v = e.*s.field;
      if (v > 0 && std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    }
  }
  if (lo > hi) lo = 1e-3, hi = 1;
  double l0 = std::floor(std::log10(lo)), l1 = std::ceil(std::log10(hi));
  if (l1 <= l0) l1 = l0 + 1;
  const double px0 = left, px1 = W - right, py0 = H - bottom, py1 = top;
  auto X = [&](double step) { return px0 + (px1 - px0) * step / max_step; };
  auto Y = [&](double v) { return py0 + (py1 - py0) * (std::log10(v) - l0) / (l1 - l0); };
  const Color grid{225, 225, 225}, axis{60, 60, 60};
  for (double d = l0; d <= l1 + 1e-9; d += 1) {
    double y = Y(std::pow(10.0, d));
    img.line(px0, y, px1, y, grid, 1);
    char buf[16];
    std::snprintf(buf, sizeof buf, "1e%d", int(d));
    img.text(int(px0) - 60, int(y) - 7, buf, axis);
  }
  for (int i = 0; i <= 5; ++i) {
    double s = max_step * i / 5.0, x = X(s);
    img.line(x, py0, x, py1, grid, 1);
    img.text(int(x) - 18, int(py0) + 10, std::to_string(int(std::lround(s))), axis);
  }
  img.line(px0, py0, px1, py0, axis, 2);
  img.line(px0, py0, px0, py1, axis, 2);
  img.text(int((px0 + px1) / 2) - 24, H - 24, "step", axis);
  for (const Series& s : series) {
    bool have = false;
    double xp = 0, yp = 0;
    for (const auto& e : history) {
      double v = e.*s.field;
      if (!(v > 0) || !std::isfinite(v)) {
        have = false;
        continue;
      }
      double x = X(e.step), y = Y(v);
      if (have) img.line(xp, yp, x, y, s.color, s.field == &TrainLogEntry::loss ? 3 : 2);
      xp = x, yp = y, have = true;
    }
  }
  int ly = top + 10;
  for (const Series& s : series) {
    img.line(W - right + 20, ly + 7, W - right + 50, ly + 7, s.color, 3);
    img.text(W - right + 60, ly, s.name, s.color);
    ly += 26;
  }
  std::string png;
  if (!stbi_write_png_to_func(append, &png, W, H, 3, img.rgb.data(), W * 3))
    throw Error(path, "PNG encoding failed");
  write_file_atomic(path, png.data(), png.size());
}

} // namespace tactile::cli
