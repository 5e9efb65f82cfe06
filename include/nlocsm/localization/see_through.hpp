#pragma once
// Beams through walls: a pose puts a scan's returns on the map, and every beam crossed free space
// up to its return. A wall of the map on that way says the pose (or the map) is wrong. The right
// pose in the right map leaves few such beams (a door opened, a person); a wrong one, many.

#include <cstddef>
#include <cstdint>

#include "nlocsm/point_scan.hpp"
#include "nlocsm/pose2d.hpp"
#include "nlocsm/probability_grid.hpp"

namespace nlocsm::localization {

struct SeeThroughCount {
  std::size_t beams = 0;    ///< beams long enough to be checked
  std::size_t through = 0;  ///< of those, beams that met a wall before their return
  double fraction() const {
    return beams ? static_cast<double>(through) / static_cast<double>(beams) : 0.0;
  }
};

/// For each point (sensor frame) at the sensor pose `sensor`, the ray from the sensor to margin_m
/// short of the return is walked over `map` in steps of half a cell; a beam meeting a cell whose
/// 8-bit value reaches `wall_cell` counts. Beams shorter than 2 margin_m are not checked (a
/// return on a wall's near side lies within a cell or two of it); non-finite points neither.
/// Cells off the map are no wall (and are not walked).
SeeThroughCount count_see_through(const ProbabilityGrid& map, const Pose2D& sensor,
                                  const PointScan& points, std::uint8_t wall_cell, double margin_m);

}  // namespace nlocsm::localization
