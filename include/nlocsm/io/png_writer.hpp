#pragma once
// RGB pictures of maps and scans, written as PNG.

#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "nlocsm/point_scan.hpp"
#include "nlocsm/pose2d.hpp"
#include "nlocsm/probability_grid.hpp"

namespace nlocsm::io {

using Rgb = std::array<std::uint8_t, 3>;

class RgbImage {
 public:
  RgbImage(int width, int height, Rgb fill = {255, 255, 255});
  int width() const { return width_; }
  int height() const { return height_; }
  void set(int x, int y, Rgb c);  ///< ignored outside; y = 0 is the top row
  Rgb get(int x, int y) const;
  const std::vector<std::uint8_t>& data() const { return data_; }

 private:
  int width_;
  int height_;
  std::vector<std::uint8_t> data_;
};

/// The grid at `scale` pixels per cell, dark = occupied, north up.
RgbImage render_grid(const ProbabilityGrid& grid, int scale);
/// Draws the scan's points at `pose` as filled squares of `radius` pixels.
void draw_scan(RgbImage& img, const ProbabilityGrid& grid, int scale, const PointScan& scan,
               const Pose2D& pose, Rgb color, int radius = 2);
/// Marks the sensor pose with a dot and a heading line.
void draw_pose(RgbImage& img, const ProbabilityGrid& grid, int scale, const Pose2D& pose,
               Rgb color);

/// The poses' positions joined by lines `width` pixels wide (a trajectory).
void draw_path(RgbImage& img, const ProbabilityGrid& grid, int scale,
               const std::vector<Pose2D>& poses, Rgb color, int width = 1);

/// Throws std::runtime_error when the file cannot be written.
void write_png(const std::filesystem::path& path, const RgbImage& img);

}  // namespace nlocsm::io
