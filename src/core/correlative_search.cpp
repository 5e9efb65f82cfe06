#include "nlocsm/correlative_search.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "cell_row_sums.hpp"

namespace nlocsm {

using detail::kLanes;
using detail::sum_rows;

int search_half_steps(double window, double step) {
  if (!(step > 0.0) || !(window > 0.0)) return 0;
  // Capped below int overflow (undefined behaviour); no search takes that many anyway
  // (ScanMatcher refuses more than kMaxWindowSteps).
  return static_cast<int>(std::min(std::floor(window / step + 0.5), 1e9));
}

CorrelativeSearchResult CorrelativeSearch::search(const GridLevel& level, const PointBuffer& points,
                                                  const Pose2D& center,
                                                  const SearchWindow& window) {
  const int n = search_half_steps(window.linear_window_m, level.cell_size());
  const int na = search_half_steps(window.angular_window_rad, window.angular_step_rad);
  const int side = 2 * n + 1;
  const int row_len = (side + kLanes - 1) / kLanes * kLanes;
  const int pad = GridLevel::kPad;
  // With the window within the zero border, a point is clamped into the border instead of being
  // tested: there it reads only zeros, which is what the cells outside the map hold.
  const bool clamped = row_len <= pad && side <= pad;
  acc32_.assign(static_cast<std::size_t>(side) * row_len, 0);
  offsets_.resize(points.size());
  us_.resize(points.size());
  vs_.resize(points.size());

  const float lo = static_cast<float>(-pad);
  const float u_hi = static_cast<float>(level.width() + pad - row_len);
  const float v_hi = static_cast<float>(level.height() + pad - side);
  const float span = static_cast<float>(side - 1);
  const std::uint8_t* origin = level.cell_ptr(0, 0);
  const std::ptrdiff_t stride = level.stride();

  CorrelativeSearchResult best;
  best.pose = center;
  BestCandidate choice;
  const bool penalised = window.translation_penalty > 0.0 || window.rotation_penalty > 0.0;
  AngleSweep sweep(center.theta, na, window.angular_step_rad);
  for (int a = -na; a <= na; ++a, sweep.next()) {
    const double theta = center.theta + a * window.angular_step_rad;
    const ScanPlacement place(level, center, n, sweep.cos(), sweep.sin());
    std::fill(acc32_.begin(), acc32_.end(), 0u);
    // (1) Rotate every point once and find the cell of its lower-left candidate.
    for (std::size_t k = 0; k < points.size(); ++k) {
      us_[k] = place.u(points.x[k], points.y[k]);
      vs_[k] = place.v(points.x[k], points.y[k]);
    }
    std::size_t count = 0;
    if (clamped) {
      for (std::size_t k = 0; k < points.size(); ++k) {
        // (lo < x ? x : lo) maps NaN to lo; a clamped point reads only the zero border.
        const float u = std::min(u_hi, lo < us_[k] ? us_[k] : lo);
        const float v = std::min(v_hi, lo < vs_[k] ? vs_[k] : lo);
        offsets_[k] = static_cast<std::ptrdiff_t>(floor_to_int(v)) * stride + floor_to_int(u);
      }
      count = points.size();
    } else {
      for (std::size_t k = 0; k < points.size(); ++k) {
        const float u = us_[k], v = vs_[k];
        if (u >= lo && v >= lo && u < u_hi + 1.0f && v < v_hi + 1.0f) {
          offsets_[count++] = static_cast<std::ptrdiff_t>(floor_to_int(v)) * stride + floor_to_int(u);
        } else if (u >= -span && v >= -span && u < static_cast<float>(level.width()) &&
                   v < static_cast<float>(level.height())) {
          // A large window near the map edge: checked reads (0 outside the map).
          const int i0 = floor_to_int(u);
          const int j0 = floor_to_int(v);
          for (int r = 0; r < side; ++r) {
            for (int q = 0; q < side; ++q) {
              acc32_[static_cast<std::size_t>(r) * row_len + q] += level.at(i0 + q, j0 + r);
            }
          }
        }
        // Otherwise the whole footprint is off the map and scores 0.
      }
    }
    // (2) Sum rows of cells, eight candidates at a time.
    for (int r = 0; r < side; ++r) {
      for (int q0 = 0; q0 < row_len; q0 += kLanes) {
        const std::uint8_t* row = origin + r * stride + q0;
        sum_rows(row, offsets_.data(), count,
                 acc32_.data() + static_cast<std::size_t>(r) * row_len + q0);
      }
    }
    // (3) Best candidate of this angle; ties go to the one nearest the initial pose.
    for (int r = 0; r < side; ++r) {
      for (int q = 0; q < side; ++q) {
        const std::uint64_t raw = acc32_[static_cast<std::size_t>(r) * row_len + q];
        const long rank = static_cast<long>((q - n) * (q - n) + (r - n) * (r - n) + a * a);
        const bool better =
            penalised ? choice.offer(raw, rank,
                                     search_penalty(
                                         window, points.size(), (q - n) * level.cell_size(),
                                         (r - n) * level.cell_size(), a * window.angular_step_rad))
                      : choice.offer(raw, rank);
        if (better) {
          best.pose = Pose2D{center.x + (q - n) * level.cell_size(),
                             center.y + (r - n) * level.cell_size(), normalize_angle(theta)};
        }
      }
    }
  }
  best.raw_score = choice.raw;
  best.candidates = window_candidates(n, na);
  best.evaluated = best.candidates;
  return best;
}

}  // namespace nlocsm
