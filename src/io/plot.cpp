#include "nlocsm/io/plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <limits>

#define STB_TRUETYPE_IMPLEMENTATION
#define STBTT_STATIC
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wsign-compare"
#include <stb/stb_truetype.h>
#pragma GCC diagnostic pop

namespace nlocsm::io {
namespace {

const char* const kFontPath = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

struct Font {
  std::vector<unsigned char> data;
  stbtt_fontinfo info{};
  bool ok = false;
  Font() {
    std::ifstream in(kFontPath, std::ios::binary);
    data.assign(std::istreambuf_iterator<char>(in), {});
    ok = !data.empty() && stbtt_InitFont(&info, data.data(), 0) != 0;
  }
};

const Font& font() {
  static const Font f;
  return f;
}

Rgb blend(Rgb a, Rgb b, int alpha) {  // alpha of b in 0..255
  Rgb r;
  for (int k = 0; k < 3; ++k)
    r[k] = static_cast<std::uint8_t>((a[k] * (255 - alpha) + b[k] * alpha) / 255);
  return r;
}

// Draws text with its baseline-left (or centre, or right) at (x, y); returns its width.
int text(RgbImage& img, int x, int y, const std::string& s, float px, Rgb color, int align = 0,
         bool vertical = false) {
  const Font& f = font();
  if (!f.ok || s.empty()) return 0;
  const float scale = stbtt_ScaleForPixelHeight(&f.info, px);
  int width = 0;
  for (char ch : s) {
    int adv = 0, lsb = 0;
    stbtt_GetCodepointHMetrics(&f.info, ch, &adv, &lsb);
    width += static_cast<int>(std::lround(static_cast<float>(adv) * scale));
  }
  int pen = align == 0 ? 0 : align == 1 ? -width / 2 : -width;
  for (char ch : s) {
    int w = 0, h = 0, xo = 0, yo = 0;
    unsigned char* bmp = stbtt_GetCodepointBitmap(&f.info, 0, scale, ch, &w, &h, &xo, &yo);
    for (int j = 0; j < h; ++j) {
      for (int i = 0; i < w; ++i) {
        const int a = bmp[j * w + i];
        if (a == 0) continue;
        const int gx = pen + xo + i, gy = yo + j;
        const int px_x = vertical ? x + gy : x + gx;
        const int px_y = vertical ? y - gx : y + gy;
        if (px_x < 0 || px_y < 0 || px_x >= img.width() || px_y >= img.height()) continue;
        img.set(px_x, px_y, blend(img.get(px_x, px_y), color, a));
      }
    }
    stbtt_FreeBitmap(bmp, nullptr);
    int adv = 0, lsb = 0;
    stbtt_GetCodepointHMetrics(&f.info, ch, &adv, &lsb);
    pen += static_cast<int>(std::lround(static_cast<float>(adv) * scale));
  }
  return width;
}

void fill(RgbImage& img, int x0, int y0, int x1, int y1, Rgb c) {
  for (int y = std::max(0, y0); y < std::min(img.height(), y1); ++y) {
    for (int x = std::max(0, x0); x < std::min(img.width(), x1); ++x) img.set(x, y, c);
  }
}

void line(RgbImage& img, double x0, double y0, double x1, double y1, Rgb c, int thick = 1) {
  const int steps = static_cast<int>(std::max(std::abs(x1 - x0), std::abs(y1 - y0))) + 1;
  for (int k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) / steps;
    const int x = static_cast<int>(std::lround(x0 + t * (x1 - x0)));
    const int y = static_cast<int>(std::lround(y0 + t * (y1 - y0)));
    fill(img, x - thick / 2, y - thick / 2, x - thick / 2 + thick, y - thick / 2 + thick, c);
  }
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
  const double span = hi - lo;
  if (!(span > 0)) return {lo};
  const double raw = span / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  }
  std::vector<double> t;
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step) t.push_back(v);
  return t;
}

std::string fmt(double v) {
  char buf[32];
  if (std::abs(v) < 1e-12) return "0";
  if (v != 0.0 && (std::abs(v) < 1e-3 || std::abs(v) >= 1e5)) {
    std::snprintf(buf, sizeof buf, "%.0e", v);
  } else {
    std::snprintf(buf, sizeof buf, "%g", v);
  }
  return buf;
}

}  // namespace

RgbImage render(const LinePlot& p, int width, int height) {
  RgbImage img(width, height);
  const int left = 90, right = 30, top = 50, bottom = 70;
  const int pw = width - left - right, ph = height - top - bottom;
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  auto ty = [&](double y) { return p.log_y ? std::log10(std::max(y, 1e-300)) : y; };
  for (const Series& s : p.series) {
    for (std::size_t k = 0; k < s.x.size() && k < s.y.size(); ++k) {
      if (!std::isfinite(s.x[k]) || !std::isfinite(s.y[k]) || (p.log_y && s.y[k] <= 0)) continue;
      xmin = std::min(xmin, s.x[k]);
      xmax = std::max(xmax, s.x[k]);
      ymin = std::min(ymin, ty(s.y[k]));
      ymax = std::max(ymax, ty(s.y[k]));
    }
  }
  for (const auto& h : p.hlines) {
    ymin = std::min(ymin, ty(h.first));
    ymax = std::max(ymax, ty(h.first));
  }
  if (!std::isfinite(xmin)) xmin = 0, xmax = 1, ymin = 0, ymax = 1;
  if (xmax <= xmin) xmax = xmin + 1;
  if (ymax <= ymin) ymax = ymin + 1;
  const double ypad = 0.05 * (ymax - ymin);
  ymin -= ypad;
  ymax += ypad;
  if (!p.log_y && ymin > 0 && ymin < 0.3 * ymax) ymin = 0;
  auto sx = [&](double x) { return left + (x - xmin) / (xmax - xmin) * pw; };
  auto sy = [&](double y) { return top + ph - (ty(y) - ymin) / (ymax - ymin) * ph; };
  const Rgb grid{225, 225, 225}, axis{60, 60, 60};
  for (double t : nice_ticks(xmin, xmax, 8)) {
    const double x = sx(t);
    line(img, x, top, x, top + ph, grid);
    text(img, static_cast<int>(x), top + ph + 20, fmt(t), 14, axis, 1);
  }
  if (p.log_y) {
    for (int e = static_cast<int>(std::floor(ymin)); e <= static_cast<int>(std::ceil(ymax)); ++e) {
      if (e < ymin || e > ymax) continue;
      const double y = top + ph - (e - ymin) / (ymax - ymin) * ph;
      line(img, left, y, left + pw, y, grid);
      text(img, left - 8, static_cast<int>(y) + 5, fmt(std::pow(10.0, e)), 14, axis, 2);
    }
  } else {
    for (double t : nice_ticks(ymin, ymax, 6)) {
      const double y = sy(t);
      line(img, left, y, left + pw, y, grid);
      text(img, left - 8, static_cast<int>(y) + 5, fmt(t), 14, axis, 2);
    }
  }
  line(img, left, top + ph, left + pw, top + ph, axis);
  line(img, left, top, left, top + ph, axis);
  for (std::size_t q = 0; q < p.hlines.size(); ++q) {
    const auto& h = p.hlines[q];
    const double y = sy(h.first);
    for (int x = left; x < left + pw; x += 8) line(img, x, y, x + 4, y, {200, 40, 40});
    // Alternate sides so that close reference lines keep readable labels.
    const bool right_side = q % 2 == 0;
    text(img, right_side ? left + pw - 4 : left + 6, static_cast<int>(y) - 5, h.second, 13,
         {200, 40, 40}, right_side ? 2 : 0);
  }
  for (const Series& s : p.series) {
    double px = 0, py = 0;
    bool have = false;
    for (std::size_t k = 0; k < s.x.size() && k < s.y.size(); ++k) {
      if (!std::isfinite(s.y[k]) || (p.log_y && s.y[k] <= 0)) {
        have = false;
        continue;
      }
      const double x = sx(s.x[k]), y = sy(s.y[k]);
      if (have) line(img, px, py, x, y, s.color, 2);
      if (s.markers)
        fill(img, static_cast<int>(x) - 2, static_cast<int>(y) - 2, static_cast<int>(x) + 3,
             static_cast<int>(y) + 3, s.color);
      px = x, py = y, have = true;
    }
  }
  text(img, width / 2, 30, p.title, 20, {20, 20, 20}, 1);
  text(img, left + pw / 2, height - 22, p.x_label, 16, axis, 1);
  text(img, 24, top + ph / 2, p.y_label, 16, axis, 1, true);
  int ly = top + 14;
  for (const Series& s : p.series) {
    fill(img, left + 16, ly - 9, left + 34, ly - 5, s.color);
    text(img, left + 40, ly, s.name, 14, {30, 30, 30});
    ly += 20;
  }
  return img;
}

RgbImage render(const GanttChart& g, int width, int height) {
  RgbImage img(width, height);
  const int left = 230, right = 30, top = 50, bottom = 60;
  const int pw = width - left - right, ph = height - top - bottom;
  double xmax = 1;
  for (const auto& b : g.boxes) xmax = std::max(xmax, b.end);
  const int rows = std::max<int>(1, static_cast<int>(g.rows.size()));
  const double rh = static_cast<double>(ph) / rows;
  auto sx = [&](double x) { return left + x / xmax * pw; };
  const Rgb grid{230, 230, 230}, axis{60, 60, 60};
  for (double t : nice_ticks(0, xmax, 12)) {
    line(img, sx(t), top, sx(t), top + ph, grid);
    text(img, static_cast<int>(sx(t)), top + ph + 18, fmt(t), 13, axis, 1);
  }
  for (int r = 0; r < rows; ++r) {
    text(img, left - 10, static_cast<int>(top + (r + 0.5) * rh) + 5, g.rows[r], 14, axis, 2);
  }
  for (const auto& b : g.boxes) {
    const int y0 = static_cast<int>(top + b.row * rh + 0.15 * rh);
    const int y1 = static_cast<int>(top + (b.row + 1) * rh - 0.15 * rh);
    const int x0 = static_cast<int>(sx(b.start)), x1 = static_cast<int>(sx(b.end));
    fill(img, x0 + 1, y0, x1, y1, b.color);
    text(img, (x0 + x1) / 2, (y0 + y1) / 2 + 5, b.label, 12, {255, 255, 255}, 1);
  }
  line(img, left, top + ph, left + pw, top + ph, axis);
  text(img, width / 2, 30, g.title, 19, {20, 20, 20}, 1);
  text(img, left + pw / 2, height - 18, g.x_label, 15, axis, 1);
  return img;
}

}  // namespace nlocsm::io
