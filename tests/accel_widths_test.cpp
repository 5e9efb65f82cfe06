// The datapath widths against the paper's NRMSE bounds (docs/precision.md): precise_datapath()
// meets them on every pose of the nrmse experiment, paper_datapath() does not.

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "nlocsm/accel/experiments.hpp"
#include "nlocsm/grid_pyramid.hpp"
#include "nlocsm/point_scan.hpp"
#include "nlocsm/sim/scenes.hpp"

namespace nlocsm::accel {
namespace {

namespace fs = std::filesystem;

// The nrmse experiment as `nlocsm accel nrmse` runs it: 200 poses, seed 7.
NrmseRun nrmse_experiment(const DatapathConfig& d) {
  AcceleratorConfig c;
  c.datapath = d;
  return run_nrmse(sim::corner_room(), sim::corner_truth(), 200, 7, c);
}

TEST(AccelWidths, PreciseDatapathMeetsTheBoundsOnEveryPose) {
  const NrmseRun r = nrmse_experiment(precise_datapath());
  ASSERT_EQ(r.h.size(), 200u);
  for (std::size_t p = 0; p < r.h.size(); ++p) {
    EXPECT_LT(r.h[p], 0.05) << "pose " << p << ": NRMSE(H) = " << r.h[p];
    EXPECT_LT(r.k[p], 0.04) << "pose " << p << ": NRMSE(K) = " << r.k[p];
  }
}

TEST(AccelWidths, PaperDatapathMissesTheBounds) {
  const NrmseRun r = nrmse_experiment(paper_datapath());
  const NrmseSummary s = summarize(r.h, r.k);
  // The finding of docs/precision.md: about a quarter of the poses miss the K bound.
  EXPECT_GE(s.k_fail, 30) << "NRMSE(K) max " << s.k_max;
  EXPECT_GT(s.h_fail, 0) << "NRMSE(H) max " << s.h_max;
  EXPECT_GT(s.k_max, 1.0);
}

TEST(AccelWidths, CostProxyOrdersTheConfigurations) {
  EXPECT_LT(datapath_cost(paper_datapath()).total(), datapath_cost(lean_datapath()).total());
  EXPECT_LT(datapath_cost(lean_datapath()).total(), datapath_cost(precise_datapath()).total());
  EXPECT_LT(datapath_cost(precise_datapath()).total(), datapath_cost(widest_datapath()).total());
  EXPECT_EQ(datapath_cost(paper_datapath()).multiplier_area,
            4 * 15 * 24 + 10 * 11 * 11 + 2 * 11 * 24 + 6 * 25 * 25 + 3 * 25 * 11 + 11 * 11);
}

TEST(AccelWidths, ExactReferenceAgreesWithTheFloatEngine) {
  // The double-precision reference that measures the floor must be the float engine's H and K.
  const sim::Scene scene = sim::corner_room();
  const GridLevel level(scene.grid, 1);
  PointBuffer buf;
  buf.assign(scene.world.simulate_scan(sim::corner_truth(), sim::LaserModel{}, nullptr));
  const Pose2D pose{sim::corner_truth().x + 0.03, sim::corner_truth().y - 0.02, 0.01};
  HessianDerivs f = compute_hessian_derivs(level, buf, pose);
  const double cell = level.cell_size();
  const Eigen::Vector3d to_cells(cell, cell, 1.0);
  f.H = to_cells.asDiagonal() * f.H * to_cells.asDiagonal();
  f.K = to_cells.asDiagonal() * f.K;
  const HessianDerivs e = exact_hessian_derivs_in_cells(level, buf, pose, false);
  EXPECT_LT(nrmse(f.H, e.H), 1e-4);
  EXPECT_LT(nrmse(Eigen::MatrixXd(f.K), Eigen::MatrixXd(e.K)), 1e-3);
  // The map memory's cells (c/256) move values and gradients by up to 0.4 %: H by up to
  // 1 - (255/256)^2 (a free cell, 26, against the zero outside the map).
  const HessianDerivs m = exact_hessian_derivs_in_cells(level, buf, pose, true);
  EXPECT_GT(nrmse(e.H, m.H), 0.0);
  EXPECT_LT(nrmse(e.H, m.H), 1.0 - (255.0 / 256) * (255.0 / 256));
}

int run(const std::string& args) {
  const std::string cmd = std::string(NLOCSM_CLI) + " " + args;
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

nlohmann::json run_json(const std::string& args, const fs::path& dir) {
  const fs::path out = dir / "out.json";
  EXPECT_EQ(run(args + " --json --out " + (dir / "rep").string() + " >" + out.string()), 0) << args;
  std::ifstream in(out);
  return nlohmann::json::parse(in);
}

TEST(AccelWidths, CommandLineSelectsTheDatapathBeforeThePerSignalOptions) {
  const fs::path dir = fs::temp_directory_path() / "nlocsm_accel_widths_cli";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const double precise = run_json("accel nrmse --datapath precise", dir)["nrmse_k"]["max"];
  EXPECT_LT(precise, 0.04);
  // --coordinate-frac applies on top of --datapath, wherever it stands on the line.
  const double narrowed =
      run_json("accel nrmse --coordinate-frac 8 --datapath precise", dir)["nrmse_k"]["max"];
  EXPECT_GT(narrowed, 0.04);
  EXPECT_NE(run("accel nrmse --datapath bogus >/dev/null 2>&1"), 0);

  const nlohmann::json w = run_json("accel widths --check-seeds 2 --worst 1", dir);
  ASSERT_TRUE(w.contains("candidates"));
  bool seen = false;
  for (const auto& c : w["candidates"]) {
    if (c["name"] != "precise") continue;
    seen = true;
    EXPECT_TRUE(c["meets_bounds_on_every_pose"].get<bool>());
    EXPECT_EQ(c["checks"].size(), 2u);  // corner and indoor
  }
  EXPECT_TRUE(seen);
  EXPECT_TRUE(fs::exists(dir / "rep" / "widths.json"));
  EXPECT_TRUE(fs::exists(dir / "rep" / "widths-poses.png"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace nlocsm::accel
