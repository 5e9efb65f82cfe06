"""nlocsm: 2D LiDAR scan matching against occupancy probability grids, and streaming SLAM.

NLO-CSM: a correlative coarse search on a max-pooled grid, then Gauss-Newton fine matching
(conventional CSM too). The work is done by the C++ library; this package is a thin binding.

    import numpy as np, nlocsm
    grid = nlocsm.load_map("map.yaml")                 # or nlocsm.Grid(array, resolution, origin)
    matcher = nlocsm.ScanMatcher(grid, nlocsm.MatchConfig.default())
    result = matcher.match(points, initial=(x, y, theta))   # points: (N, 2) float array
    print(result.status, result.pose, result.score)

Streaming SLAM, scan by scan (the library's slam::Slam, as `nlocsm slam` runs it):

    slam = nlocsm.Slam(nlocsm.SlamConfig())            # or SlamConfig.from_yaml / .load
    update = slam.add_scan(stamp, points, odometry=(x, y, theta))
    slam.finish(); trajectory = slam.trajectory(); grid = slam.map()

and a Carmen log read the same way (carmen_log_rules, CarmenLogReader, CarmenOdometryPoses; see
examples/python/slam_log.py).

Localisation on a fixed map, scan by scan (the library's localization::Localizer, as `nlocsm
localize` runs it):

    loc = nlocsm.Localizer(nlocsm.load_map("map.yaml"), nlocsm.LocalizerConfig())
    loc.set_pose((x, y, theta))                        # or not: a global localisation
    update = loc.add_scan(stamp, points, odometry=(x, y, theta))
    print(update.state, update.pose, update.verdict)   # "tracking", Pose2D(...), "accepted"

(see examples/python/localize_log.py).

Conventions: metres and radians; scan points in the sensor frame (x forward, y left); poses in
the map frame. Grid arrays are indexed [j, i] with row 0 at the BOTTOM of the map (y = origin y),
as the C++ ProbabilityGrid stores them; a map_server PGM image has row 0 at the top
(image = numpy.flipud(grid.cells())). The GIL is released while matching; one ScanMatcher
serialises concurrent calls, so use one per thread to match in parallel. A Slam releases the GIL
while it works, and its methods may be called from any thread; so does a Localizer.
"""

from ._nlocsm import (
    Algorithm,
    CarmenLogReader,
    CarmenLogRules,
    CarmenOdometryPoses,
    CarmenScan,
    GradientFormula,
    Grid,
    Localizer,
    LocalizerConfig,
    LocalizerUpdate,
    MatchConfig,
    MatchResult,
    Pose2D,
    RefinerConfig,
    ScanMatcher,
    SearchMethod,
    SearchWindow,
    Slam,
    SlamConfig,
    SlamLag,
    SlamUpdate,
    __version__,
    carmen_log_rules,
    default_profile,
    full_grid_profile,
    load_map,
    normalize_angle,
    paper_profile,
    points_from_ranges,
    profile_by_name,
    save_map,
)

__all__ = [
    "Algorithm",
    "CarmenLogReader",
    "CarmenLogRules",
    "CarmenOdometryPoses",
    "CarmenScan",
    "GradientFormula",
    "Grid",
    "Localizer",
    "LocalizerConfig",
    "LocalizerUpdate",
    "MatchConfig",
    "MatchResult",
    "Pose2D",
    "RefinerConfig",
    "ScanMatcher",
    "SearchMethod",
    "SearchWindow",
    "Slam",
    "SlamConfig",
    "SlamLag",
    "SlamUpdate",
    "__version__",
    "carmen_log_rules",
    "default_profile",
    "full_grid_profile",
    "load_map",
    "normalize_angle",
    "paper_profile",
    "points_from_ranges",
    "profile_by_name",
    "save_map",
]
