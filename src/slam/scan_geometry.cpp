#include "nlocsm/slam/scan_geometry.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

namespace nlocsm::slam {

std::optional<Eigen::Vector2d> unconstrained_direction(const PointScan& points, double ratio,
                                                       double max_gap_m) {
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  int normals = 0;
  const std::size_t n = points.size();
  // The neighbours a baseline away on each side: closer ones are 1 cm apart beside the robot,
  // where the range noise alone turns their normal anywhere.
  constexpr double kBaseline = 0.1;
  constexpr std::size_t kReach = 6;
  for (std::size_t k = 0; k < n; ++k) {
    const Eigen::Vector2d& p = points[k];
    const double gap = std::max(max_gap_m, 0.05 * p.norm());
    auto neighbour = [&](int dir) -> const Eigen::Vector2d* {
      for (std::size_t step = 1; step <= kReach; ++step) {
        if (dir < 0 ? step > k : k + step >= n) return nullptr;
        const Eigen::Vector2d& q = points[dir < 0 ? k - step : k + step];
        const double d = (q - p).norm();
        if (d > gap) return nullptr;
        if (d >= kBaseline) return &q;
      }
      return nullptr;
    };
    const Eigen::Vector2d* a = neighbour(-1);
    const Eigen::Vector2d* b = neighbour(+1);
    if (!a || !b) continue;
    const Eigen::Vector2d t = *b - *a;
    const double len = t.norm();
    if (!(len > 0.0)) continue;
    const Eigen::Vector2d normal(-t.y() / len, t.x() / len);
    scatter += normal * normal.transpose();
    ++normals;
  }
  if (normals < 10) return std::nullopt;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(scatter);  // ascending
  if (eig.eigenvalues()(0) >= ratio * eig.eigenvalues()(1)) return std::nullopt;
  // The normals all lie near the larger eigenvector: the smaller one is the free direction.
  return eig.eigenvectors().col(0).normalized();
}

}  // namespace nlocsm::slam
