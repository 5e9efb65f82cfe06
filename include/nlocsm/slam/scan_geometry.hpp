#pragma once
// What a scan's surfaces can tell about its position: the normals of the walls it sees. A scan
// down a corridor sees normals across it only, so no match can place it along it; a map built
// from a few such scans still has structure along the corridor (the hit pattern of the scans
// inserted: beams 1 degree apart strike a side wall at spaced points), which a match locks onto.
// The front end takes the position along such a direction from the prediction instead.

#include <optional>

#include <Eigen/Core>

#include "nlocsm/point_scan.hpp"

namespace nlocsm::slam {

/// The unit direction (in the points' frame) that the scan's surfaces do not constrain, when
/// the spread of its normals is that thin: the smaller eigenvalue of the normals' scatter is
/// below `ratio` times the larger. Normals come from each point's neighbours in scan order
/// 10 cm away on either side, skipped across gaps (a neighbour farther than `max_gap_m` or 5 % of the range).
/// Nothing when the surfaces constrain both directions or there are too few normals (< 10).
std::optional<Eigen::Vector2d> unconstrained_direction(const PointScan& points, double ratio,
                                                       double max_gap_m = 0.3);

}  // namespace nlocsm::slam
