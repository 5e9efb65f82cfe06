#include "nlocsm/io/png_writer.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include <zlib.h>

namespace {

// zlib's fastest level (zlib is a dependency anyway) instead of stb's own deflate: a large map
// writes in a fraction of the time, at about the same size.
unsigned char* zlib_compress(unsigned char* data, int data_len, int* out_len, int /*quality*/) {
  uLongf len = compressBound(static_cast<uLong>(data_len));
  auto* out = static_cast<unsigned char*>(std::malloc(len));
  if (!out) return nullptr;
  if (compress2(out, &len, data, static_cast<uLong>(data_len), Z_BEST_SPEED) != Z_OK) {
    std::free(out);
    return nullptr;
  }
  *out_len = static_cast<int>(len);
  return out;
}

}  // namespace

#define STBIW_ZLIB_COMPRESS zlib_compress
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#include <stb/stb_image_write.h>
#pragma GCC diagnostic pop

namespace nlocsm::io {
namespace {

// World point to pixel (x right, y down).
bool to_pixel(const ProbabilityGrid& grid, int scale, const Eigen::Vector2d& p, int& px, int& py) {
  const double u = (p.x() - grid.origin().x()) / grid.resolution() * scale;
  const double v = (p.y() - grid.origin().y()) / grid.resolution() * scale;
  if (!(u > -1e6 && u < 1e6 && v > -1e6 && v < 1e6)) return false;
  px = static_cast<int>(std::floor(u));
  py = grid.height() * scale - 1 - static_cast<int>(std::floor(v));
  return true;
}

}  // namespace

RgbImage::RgbImage(int width, int height, Rgb fill) : width_(width), height_(height) {
  if (width <= 0 || height <= 0 || static_cast<long long>(width) * height > (1LL << 28)) {
    throw std::invalid_argument("image size out of range");
  }
  data_.resize(static_cast<std::size_t>(width) * height * 3);
  for (std::size_t k = 0; k < data_.size(); k += 3) {
    data_[k] = fill[0];
    data_[k + 1] = fill[1];
    data_[k + 2] = fill[2];
  }
}

void RgbImage::set(int x, int y, Rgb c) {
  if (x < 0 || y < 0 || x >= width_ || y >= height_) return;
  std::uint8_t* p = data_.data() + (static_cast<std::size_t>(y) * width_ + x) * 3;
  p[0] = c[0];
  p[1] = c[1];
  p[2] = c[2];
}

Rgb RgbImage::get(int x, int y) const {
  const std::uint8_t* p = data_.data() + (static_cast<std::size_t>(y) * width_ + x) * 3;
  return {p[0], p[1], p[2]};
}

RgbImage render_grid(const ProbabilityGrid& grid, int scale) {
  RgbImage img(grid.width() * scale, grid.height() * scale);
  for (int j = 0; j < grid.height(); ++j) {
    for (int i = 0; i < grid.width(); ++i) {
      const auto g = static_cast<std::uint8_t>(255 - grid.raw({i, j}));
      for (int dy = 0; dy < scale; ++dy) {
        for (int dx = 0; dx < scale; ++dx) {
          img.set(i * scale + dx, (grid.height() - 1 - j) * scale + dy, {g, g, g});
        }
      }
    }
  }
  return img;
}

void draw_scan(RgbImage& img, const ProbabilityGrid& grid, int scale, const PointScan& scan,
               const Pose2D& pose, Rgb color, int radius) {
  for (const auto& p : scan) {
    int px = 0, py = 0;
    if (!to_pixel(grid, scale, pose.transform(p), px, py)) continue;
    for (int dy = -radius; dy <= radius; ++dy) {
      for (int dx = -radius; dx <= radius; ++dx) img.set(px + dx, py + dy, color);
    }
  }
}

void draw_pose(RgbImage& img, const ProbabilityGrid& grid, int scale, const Pose2D& pose,
               Rgb color) {
  const int steps = 12 * scale;
  for (int k = 0; k <= steps; ++k) {
    const double t = 0.5 * k / steps;  // a 0.5 m heading line
    int px = 0, py = 0;
    if (to_pixel(grid, scale, pose.transform({t, 0.0}), px, py)) {
      img.set(px, py, color);
      img.set(px, py + 1, color);
    }
  }
  draw_scan(img, grid, scale, {Eigen::Vector2d::Zero()}, pose, color, 4);
}

void draw_path(RgbImage& img, const ProbabilityGrid& grid, int scale,
               const std::vector<Pose2D>& poses, Rgb color, int width) {
  const int r = std::max(0, (width - 1) / 2);
  auto dot = [&](int x, int y) {
    for (int dy = -r; dy <= r; ++dy) {
      for (int dx = -r; dx <= r; ++dx) img.set(x + dx, y + dy, color);
    }
  };
  // Bresenham between consecutive positions; segments longer than the image are skipped
  // (a pose far outside the map).
  const long long limit = 2LL * (img.width() + img.height());
  for (std::size_t k = 1; k < poses.size(); ++k) {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    if (!to_pixel(grid, scale, {poses[k - 1].x, poses[k - 1].y}, x0, y0) ||
        !to_pixel(grid, scale, {poses[k].x, poses[k].y}, x1, y1)) {
      continue;
    }
    const int dx = std::abs(x1 - x0), dy = -std::abs(y1 - y0);
    if (static_cast<long long>(dx) - dy > limit) continue;
    const int sx = x0 < x1 ? 1 : -1, sy = y0 < y1 ? 1 : -1;
    int err = dx + dy;
    for (;;) {
      dot(x0, y0);
      if (x0 == x1 && y0 == y1) break;
      const int e2 = 2 * err;
      if (e2 >= dy) err += dy, x0 += sx;
      if (e2 <= dx) err += dx, y0 += sy;
    }
  }
}

void write_png(const std::filesystem::path& path, const RgbImage& img) {
  if (stbi_write_png(path.string().c_str(), img.width(), img.height(), 3, img.data().data(),
                     img.width() * 3) == 0) {
    throw std::runtime_error(path.string() + ": cannot write PNG");
  }
}

}  // namespace nlocsm::io
