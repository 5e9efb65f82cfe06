#pragma once
// Scan points as separate float x / y arrays: the layout the search and Gauss-Newton kernels read.

#include <vector>

#include "nlocsm/point_scan.hpp"

namespace nlocsm {

struct PointBuffer {
  std::vector<float> x;
  std::vector<float> y;

  std::size_t size() const { return x.size(); }
  bool empty() const { return x.empty(); }
  void assign(const PointScan& points) {
    x.resize(points.size());
    y.resize(points.size());
    for (std::size_t k = 0; k < points.size(); ++k) {
      x[k] = static_cast<float>(points[k].x());
      y[k] = static_cast<float>(points[k].y());
    }
  }
};

}  // namespace nlocsm
