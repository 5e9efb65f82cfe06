#include "nlocsm/sim/scenes.hpp"

#include <cmath>
#include <numbers>

namespace nlocsm::sim {

Scene corner_room() {
  Scene s;
  s.world.add_rectangle({0.075, 0.075}, {9.925, 15.925});
  s.grid = s.world.rasterize(0.05, {0.0, 0.0}, 200, 320);
  return s;
}

Pose2D corner_truth() {
  return {7.992798, 14.028616, 0.0594 * std::numbers::pi / 180.0};
}
Pose2D corner_initial() {
  return {7.90, 14.10, 0.5 * std::numbers::pi / 180.0};
}

Scene indoor_scene() {
  Scene s;
  PolygonWorld& w = s.world;
  w.add_rectangle({0.075, 0.075}, {7.925, 14.925});
  w.add_wall({0.075, 5.025}, {3.025, 5.025});  // cross wall with a 1 m doorway
  w.add_wall({4.025, 5.025}, {7.925, 5.025});
  w.add_wall({0.075, 10.025}, {5.025, 10.025});
  w.add_wall({6.025, 10.025}, {7.925, 10.025});
  w.add_wall({4.025, 10.025}, {4.025, 12.025});  // wall with a door
  w.add_wall({4.025, 13.025}, {4.025, 14.925});
  w.add_wall({2.025, 1.525}, {2.025, 3.525});  // free-standing
  w.add_wall({5.0, 6.5}, {6.8, 8.3});          // slanted
  w.add_box({6.0, 2.0}, {0.6, 0.4}, 0.0);
  w.add_box({1.5, 7.5}, {0.5, 0.5}, 0.0);
  w.add_box({2.5, 12.5}, {0.8, 0.3}, 0.5);
  w.add_box({6.5, 12.0}, {0.4, 0.4}, 0.0);
  s.grid = w.rasterize(0.05, {0.0, 0.0}, 160, 300);
  return s;
}

Scene corridor() {
  Scene s;
  s.world.add_rectangle({0.525, 0.525}, {30.525, 2.525});
  s.grid = s.world.rasterize(0.05, {0.0, 0.0}, 620, 60);
  return s;
}

Pose2D random_free_pose(const ProbabilityGrid& grid, double clearance, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> ux(grid.origin().x(),
                                            grid.origin().x() + grid.width() * grid.resolution());
  std::uniform_real_distribution<double> uy(grid.origin().y(),
                                            grid.origin().y() + grid.height() * grid.resolution());
  std::uniform_real_distribution<double> ut(-3.14159, 3.14159);
  const int r = static_cast<int>(std::ceil(clearance / grid.resolution()));
  for (;;) {
    const Pose2D p{ux(rng), uy(rng), ut(rng)};
    const auto c = grid.world_to_cell({p.x, p.y});
    if (!c || c->i < r || c->j < r || c->i >= grid.width() - r || c->j >= grid.height() - r)
      continue;
    bool clear = true;
    for (int dj = -r; clear && dj <= r; ++dj) {
      for (int di = -r; clear && di <= r; ++di)
        clear = grid.probability({c->i + di, c->j + dj}) < 0.5f;
    }
    if (clear) return p;
  }
}

}  // namespace nlocsm::sim
