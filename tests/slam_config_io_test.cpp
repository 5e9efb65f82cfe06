// slam::SlamConfig in YAML: absent keys keep their defaults, present ones change exactly their
// field, dump -> parse is the identity, and every bad input is an error naming the file and the
// key.

#include "nlocsm/io/slam_config_io.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

namespace nlocsm::io {
namespace {

namespace fs = std::filesystem;
using slam::SlamConfig;

// Every field of the struct by its YAML name (the test's own list, not the library's table), as a
// double: exact for the ints, sizes and bools too.
std::vector<std::pair<std::string, double>> values(const SlamConfig& c) {
  const RefinerConfig& r = c.match.refiner;
  return {
      {"range.min_range_m", c.range.min_range_m},
      {"range.max_range_m", c.range.max_range_m},
      {"window.linear_base_m", c.window.linear_base_m},
      {"window.linear_per_m", c.window.linear_per_m},
      {"window.linear_per_rad", c.window.linear_per_rad},
      {"window.linear_max_m", c.window.linear_max_m},
      {"window.angular_base_rad", c.window.angular_base_rad},
      {"window.angular_per_rad", c.window.angular_per_rad},
      {"window.angular_per_m", c.window.angular_per_m},
      {"window.angular_max_rad", c.window.angular_max_rad},
      {"window.angular_step_rad", c.window.angular_step_rad},
      {"window.no_odometry_factor", c.window.no_odometry_factor},
      {"window.translation_penalty", c.window.translation_penalty},
      {"window.rotation_penalty", c.window.rotation_penalty},
      {"window.refine_prediction", c.window.refine_prediction},
      {"window.max_odometry_step_m", c.window.max_odometry_step_m},
      {"window.prior_residual_sigma", c.window.prior_residual_sigma},
      {"window.unconstrained_ratio", c.window.unconstrained_ratio},
      {"window.unconstrained_match_sigma_m", c.window.unconstrained_match_sigma_m},
      {"window.odometry_translation_sigma_m", c.window.odometry_translation_sigma_m},
      {"window.odometry_translation_sigma_per_m", c.window.odometry_translation_sigma_per_m},
      {"window.odometry_rotation_sigma_rad", c.window.odometry_rotation_sigma_rad},
      {"window.odometry_rotation_sigma_per_rad", c.window.odometry_rotation_sigma_per_rad},
      {"grid.resolution_m", c.grid.resolution_m},
      {"grid.hit_probability", c.grid.hit_probability},
      {"grid.miss_probability", c.grid.miss_probability},
      {"grid.min_probability", c.grid.min_probability},
      {"grid.max_probability", c.grid.max_probability},
      {"nodes.min_translation_m", c.nodes.min_translation_m},
      {"nodes.min_rotation_rad", c.nodes.min_rotation_rad},
      {"nodes.max_interval_s", c.nodes.max_interval_s},
      {"nodes.sparse_window", static_cast<double>(c.nodes.sparse_window)},
      {"submaps.nodes_per_submap", c.submaps.nodes_per_submap},
      {"trimming.enabled", static_cast<double>(c.trimming.enabled)},
      {"trimming.cell_m", c.trimming.cell_m},
      {"trimming.release_memory_every", static_cast<double>(c.trimming.release_memory_every)},
      {"trimming.fresh_submaps", c.trimming.fresh_submaps},
      {"trimming.min_fresh_cells", c.trimming.min_fresh_cells},
      {"loop_closure.enabled", static_cast<double>(c.loop_closure.enabled)},
      {"loop_closure.node_stride", static_cast<double>(c.loop_closure.node_stride)},
      {"loop_closure.max_distance_m", c.loop_closure.max_distance_m},
      {"loop_closure.min_node_separation", static_cast<double>(c.loop_closure.min_node_separation)},
      {"loop_closure.linear_window_m", c.loop_closure.linear_window_m},
      {"loop_closure.angular_window_rad", c.loop_closure.angular_window_rad},
      {"loop_closure.drift_translation_per_m", c.loop_closure.drift_translation_per_m},
      {"loop_closure.drift_rotation_per_m", c.loop_closure.drift_rotation_per_m},
      {"loop_closure.max_linear_window_m", c.loop_closure.max_linear_window_m},
      {"loop_closure.max_angular_window_rad", c.loop_closure.max_angular_window_rad},
      {"loop_closure.recent_closure_nodes", static_cast<double>(c.loop_closure.recent_closure_nodes)},
      {"loop_closure.recent_linear_window_m", c.loop_closure.recent_linear_window_m},
      {"loop_closure.recent_angular_window_rad", c.loop_closure.recent_angular_window_rad},
      {"loop_closure.angular_step_rad", c.loop_closure.angular_step_rad},
      {"loop_closure.max_points", static_cast<double>(c.loop_closure.max_points)},
      {"loop_closure.min_search_score", c.loop_closure.min_search_score},
      {"loop_closure.min_score", c.loop_closure.min_score},
      {"loop_closure.max_refinement_cells", c.loop_closure.max_refinement_cells},
      {"loop_closure.max_ambiguity", c.loop_closure.max_ambiguity},
      {"loop_closure.ambiguity_radius_m", c.loop_closure.ambiguity_radius_m},
      {"loop_closure.ambiguity_angle_rad", c.loop_closure.ambiguity_angle_rad},
      {"loop_closure.consistent_closures", static_cast<double>(c.loop_closure.consistent_closures)},
      {"loop_closure.consistency_nodes", static_cast<double>(c.loop_closure.consistency_nodes)},
      {"loop_closure.consistency_translation_m", c.loop_closure.consistency_translation_m},
      {"loop_closure.consistency_rotation_rad", c.loop_closure.consistency_rotation_rad},
      {"loop_closure.consistency_min_spread_m", c.loop_closure.consistency_min_spread_m},
      {"loop_closure.max_submaps_per_node", static_cast<double>(c.loop_closure.max_submaps_per_node)},
      {"loop_closure.max_submaps_per_linked_node", static_cast<double>(c.loop_closure.max_submaps_per_linked_node)},
      {"loop_closure.max_older_searches", static_cast<double>(c.loop_closure.max_older_searches)},
      {"loop_closure.max_older_searches_linked", static_cast<double>(c.loop_closure.max_older_searches_linked)},
      {"pose_graph.optimize_every_nodes", static_cast<double>(c.pose_graph.optimize_every_nodes)},
      {"pose_graph.local_window_nodes", static_cast<double>(c.pose_graph.local_window_nodes)},
      {"pose_graph.global_strain", c.pose_graph.global_strain},
      {"pose_graph.front_end_min_translation_sigma_m", c.pose_graph.front_end_min_translation_sigma_m},
      {"pose_graph.front_end_translation_sigma_m", c.pose_graph.front_end_translation_sigma_m},
      {"pose_graph.front_end_rotation_sigma_rad", c.pose_graph.front_end_rotation_sigma_rad},
      {"pose_graph.submap_translation_sigma_m", c.pose_graph.submap_translation_sigma_m},
      {"pose_graph.submap_rotation_sigma_rad", c.pose_graph.submap_rotation_sigma_rad},
      {"pose_graph.loop_closure_sigma", c.pose_graph.loop_closure_sigma},
      {"pose_graph.loop_closure_min_translation_sigma_m", c.pose_graph.loop_closure_min_translation_sigma_m},
      {"pose_graph.loop_closure_min_rotation_sigma_rad", c.pose_graph.loop_closure_min_rotation_sigma_rad},
      {"pose_graph.robust_loss_scale", c.pose_graph.robust_loss_scale},
      {"pose_graph.max_iterations", static_cast<double>(c.pose_graph.max_iterations)},
      {"back_end.queue_capacity", static_cast<double>(c.back_end.queue_capacity)},
      {"covariance.sigma", c.covariance.sigma},
      {"covariance.min_translation_sigma_m", c.covariance.min_translation_sigma_m},
      {"covariance.min_rotation_sigma_rad", c.covariance.min_rotation_sigma_rad},
      {"covariance.unobserved_sigma_m", c.covariance.unobserved_sigma_m},
      {"covariance.unobserved_sigma_rad", c.covariance.unobserved_sigma_rad},
      {"match.pool_factor", c.match.pool_factor},
      {"match.cell_exponent", c.match.cell_exponent},
      {"match.max_points", static_cast<double>(c.match.max_points)},
      {"match.max_point_range_m", c.match.max_point_range_m},
      {"match.refiner.coarse_to_fine", r.coarse_to_fine},
      {"match.refiner.step_control", r.step_control},
      {"match.refiner.max_iterations", r.max_iterations},
      {"match.refiner.convergence_cell_fraction", r.convergence_cell_fraction},
      {"match.refiner.pooled_convergence_cell_fraction", r.pooled_convergence_cell_fraction},
      {"match.refiner.max_step_cells", r.max_step_cells},
      {"match.refiner.pseudo_inverse", r.pseudo_inverse},
      {"match.refiner.degeneracy_ratio", r.degeneracy_ratio},
      {"match.refiner.pooled_residual_to_map_peak", r.pooled_residual_to_map_peak},
      {"match.refiner.coarse_prior_translation_weight", r.coarse_prior_translation_weight},
      {"match.refiner.coarse_prior_rotation_weight", r.coarse_prior_rotation_weight},
  };
}

// a == b field by field, except the keys in `changed`, which must differ.
void expect_same_except(const SlamConfig& a, const SlamConfig& b,
                        const std::vector<std::string>& changed = {}) {
  const auto va = values(a), vb = values(b);
  ASSERT_EQ(va.size(), vb.size());
  for (std::size_t k = 0; k < va.size(); ++k) {
    const bool should_change =
        std::find(changed.begin(), changed.end(), va[k].first) != changed.end();
    if (should_change) {
      EXPECT_NE(va[k].second, vb[k].second) << va[k].first;
    } else {
      EXPECT_EQ(va[k].second, vb[k].second) << va[k].first;
    }
  }
}

// The message of the runtime_error `f` throws ("" and a failure when it does not).
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  ADD_FAILURE() << "no std::runtime_error";
  return "";
}

std::string parse_error(const std::string& yaml) {
  return error_of([&] { parse_slam_config(yaml, "my.yaml"); });
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(SlamConfigIo, DefaultsAreValid) {
  EXPECT_FALSE(slam::validate(SlamConfig{}).has_value()) << *slam::validate(SlamConfig{});
}

TEST(SlamConfigIo, EmptyYamlGivesTheDefaults) {
  expect_same_except(parse_slam_config("", "empty.yaml"), SlamConfig{});
  expect_same_except(parse_slam_config("# only a comment\n", "comment.yaml"), SlamConfig{});
}

TEST(SlamConfigIo, PartialYamlChangesExactlyItsFields) {
  const SlamConfig c = parse_slam_config(
      "grid:\n"
      "  resolution_m: 0.1\n"
      "window:\n"
      "  refine_prediction: false\n"
      "match:\n"
      "  pool_factor: 8\n"
      "  refiner:\n"
      "    step_control: false\n",
      "partial.yaml");
  expect_same_except(c, SlamConfig{},
                     {"grid.resolution_m", "window.refine_prediction", "match.pool_factor",
                      "match.refiner.step_control"});
  EXPECT_EQ(c.grid.resolution_m, 0.1);
  EXPECT_FALSE(c.window.refine_prediction);
  EXPECT_EQ(c.match.pool_factor, 8);
  EXPECT_FALSE(c.match.refiner.step_control);
}

// A config with many fields off their defaults (doubles, ints, a size, bools both ways).
SlamConfig changed_config() {
  SlamConfig c;
  c.range.min_range_m = 0.25;
  c.range.max_range_m = 25.5;
  c.window.linear_base_m = 0.125;
  c.window.angular_max_rad = 0.375;
  c.window.no_odometry_factor = 3.0;
  c.window.translation_penalty = 0.0;
  c.window.rotation_penalty = 2.5;
  c.window.refine_prediction = false;
  c.window.max_odometry_step_m = 2.5;
  c.grid.resolution_m = 0.04;
  c.grid.hit_probability = 0.65;
  c.grid.miss_probability = 0.45;
  c.grid.min_probability = 0.12;
  c.grid.max_probability = 0.9;
  c.submaps.nodes_per_submap = 17;
  c.nodes.min_translation_m = 0.45;
  c.nodes.max_interval_s = 0.0;
  c.trimming.enabled = false;
  c.trimming.fresh_submaps = 3;
  c.loop_closure.drift_translation_per_m = 0.05;
  c.loop_closure.max_older_searches = 7;
  c.pose_graph.local_window_nodes = 55;
  c.back_end.queue_capacity = 99;
  c.covariance.sigma = 2.5;
  c.match.pool_factor = 6;
  c.match.cell_exponent = 3.0;
  c.match.max_points = 123;
  c.match.max_point_range_m = 40.0;
  c.match.refiner.coarse_to_fine = false;
  c.match.refiner.pseudo_inverse = false;
  c.match.refiner.pooled_residual_to_map_peak = false;
  c.match.refiner.max_iterations = 42;
  c.match.refiner.degeneracy_ratio = 0.002;
  c.match.refiner.coarse_prior_translation_weight = 7.5;
  return c;
}

TEST(SlamConfigIo, DumpParsesBackToTheSameValues) {
  for (const SlamConfig& c : {SlamConfig{}, changed_config()}) {
    ASSERT_FALSE(slam::validate(c).has_value()) << *slam::validate(c);
    const std::string yaml = dump_slam_config(c);
    SCOPED_TRACE(yaml);
    expect_same_except(parse_slam_config(yaml, "dump.yaml"), c);
  }
  // Every field changed_config() sets is off its default: the round trip is not the defaults'.
  expect_same_except(changed_config(), SlamConfig{},
                     {"range.min_range_m",
                      "range.max_range_m",
                      "window.linear_base_m",
                      "window.angular_max_rad",
                      "window.no_odometry_factor",
                      "window.translation_penalty",
                      "window.rotation_penalty",
                      "window.refine_prediction",
                      "window.max_odometry_step_m",
                      "grid.resolution_m",
                      "grid.hit_probability",
                      "grid.miss_probability",
                      "grid.min_probability",
                      "grid.max_probability",
                      "submaps.nodes_per_submap",
                      "nodes.min_translation_m",
                      "nodes.max_interval_s",
                      "trimming.enabled",
                      "trimming.fresh_submaps",
                      "loop_closure.drift_translation_per_m",
                      "loop_closure.max_older_searches",
                      "pose_graph.local_window_nodes",
                      "back_end.queue_capacity",
                      "covariance.sigma",
                      "match.pool_factor",
                      "match.cell_exponent",
                      "match.max_points",
                      "match.max_point_range_m",
                      "match.refiner.coarse_to_fine",
                      "match.refiner.pseudo_inverse",
                      "match.refiner.pooled_residual_to_map_peak",
                      "match.refiner.max_iterations",
                      "match.refiner.degeneracy_ratio",
                      "match.refiner.coarse_prior_translation_weight"});
}

TEST(SlamConfigIo, DumpNamesEveryParameter) {
  const std::string yaml = dump_slam_config(SlamConfig{});
  std::vector<std::string> names;
  for (const auto& [key, v] : values(SlamConfig{})) {
    names.push_back(key.substr(key.rfind('.') + 1));
    EXPECT_TRUE(contains(yaml, names.back() + ": ")) << key;
  }
  // And the dump holds nothing else: a parameter added to the library but not to values()
  // above would escape the round trip.
  std::istringstream in(yaml);
  int dumped = 0;
  for (std::string line; std::getline(in, line);) {
    const auto start = line.find_first_not_of(' '), colon = line.find(':');
    ASSERT_NE(colon, std::string::npos) << line;
    if (colon + 1 == line.size()) continue;  // a section
    const std::string name = line.substr(start, colon - start);
    ++dumped;
    EXPECT_NE(std::find(names.begin(), names.end(), name), names.end())
        << "'" << name << "' is dumped but not in this test's list";
  }
  EXPECT_EQ(dumped, static_cast<int>(names.size()));
}

// Regression: doubles were dumped with 10 significant digits, so pi / 180 or 1 / 3 did not read
// back as themselves; dump -> parse must be the identity.
TEST(SlamConfigIo, DumpKeepsFullPrecision) {
  SlamConfig c;
  c.window.angular_step_rad = std::numbers::pi / 180.0;
  c.grid.hit_probability = 2.0 / 3.0;
  const std::string yaml = dump_slam_config(c);
  const SlamConfig back = parse_slam_config(yaml, "dump.yaml");
  EXPECT_EQ(back.window.angular_step_rad, c.window.angular_step_rad)
      << "difference " << back.window.angular_step_rad - c.window.angular_step_rad;
  EXPECT_EQ(back.grid.hit_probability, c.grid.hit_probability)
      << "difference " << back.grid.hit_probability - c.grid.hit_probability;
}

TEST(SlamConfigIo, UnknownKeysAreErrorsNamingThem) {
  std::string e = parse_error("grid:\n  resolutoin_m: 0.1\n");
  EXPECT_TRUE(contains(e, "my.yaml")) << e;
  EXPECT_TRUE(contains(e, "grid.resolutoin_m")) << e;
  e = parse_error("gird:\n  resolution_m: 0.1\n");
  EXPECT_TRUE(contains(e, "gird.resolution_m")) << e;
  // A parameter outside its section, and a section given a value.
  e = parse_error("resolution_m: 0.1\n");
  EXPECT_TRUE(contains(e, "'resolution_m'")) << e;
  e = parse_error("grid: 0.1\n");
  EXPECT_TRUE(contains(e, "'grid'")) << e;
  e = parse_error("match:\n  refiner:\n    max_iteration: 3\n");
  EXPECT_TRUE(contains(e, "match.refiner.max_iteration")) << e;
}

TEST(SlamConfigIo, WrongTypesAreErrorsNamingTheKey) {
  struct Case {
    std::string yaml, key;
  };
  for (const Case& c : {
           Case{"grid:\n  resolution_m: abc\n", "grid.resolution_m"},
           Case{"match:\n  pool_factor: 2.5\n", "match.pool_factor"},
           Case{"match:\n  max_points: -5\n", "match.max_points"},  // a size
           Case{"submaps:\n  nodes_per_submap: many\n", "submaps.nodes_per_submap"},
           Case{"window:\n  refine_prediction: maybe\n", "window.refine_prediction"},
           Case{"grid:\n  resolution_m: [0.05, 0.1]\n", "grid.resolution_m"},
           Case{"grid:\n  resolution_m:\n", "grid.resolution_m"},  // null
       }) {
    SCOPED_TRACE(c.yaml);
    const std::string e = parse_error(c.yaml);
    EXPECT_TRUE(contains(e, "my.yaml")) << e;
    EXPECT_TRUE(contains(e, c.key)) << e;
  }
}

TEST(SlamConfigIo, RefusedValuesAreErrors) {
  struct Case {
    std::string yaml, names;  // `names`: what the message must mention
  };
  for (const Case& c : {
           Case{"grid:\n  resolution_m: -0.05\n", "resolution_m"},
           Case{"grid:\n  resolution_m: 0\n", "resolution_m"},
           Case{"grid:\n  resolution_m: .nan\n", "resolution_m"},
           Case{"grid:\n  hit_probability: 0.3\n", "hit_probability"},
           Case{"grid:\n  miss_probability: 0.6\n", "miss_probability"},
           Case{"grid:\n  min_probability: 0.0005\n", "grid"},
           Case{"grid:\n  max_probability: 1.0\n", "grid"},
           Case{"grid:\n  hit_probability: .nan\n", "grid"},
           Case{"submaps:\n  nodes_per_submap: 0\n", "nodes_per_submap"},
           Case{"range:\n  min_range_m: 40\n", "min_range_m"},  // above max_range_m
           Case{"window:\n  translation_penalty: -1\n", "translation_penalty"},
           Case{"window:\n  no_odometry_factor: 0.5\n", "no_odometry_factor"},
           Case{"window:\n  max_odometry_step_m: 0\n", "max_odometry_step_m"},
           Case{"match:\n  pool_factor: 0\n", "pool"},
           Case{"match:\n  cell_exponent: .inf\n", "exponent"},
       }) {
    SCOPED_TRACE(c.yaml);
    const std::string e = parse_error(c.yaml);
    EXPECT_TRUE(contains(e, "my.yaml")) << e;
    EXPECT_TRUE(contains(e, c.names)) << e;
  }
  // The edges of the probability interval are allowed.
  const SlamConfig edge =
      parse_slam_config("grid:\n  min_probability: 0.001\n  max_probability: 0.999\n", "edge.yaml");
  EXPECT_EQ(edge.grid.min_probability, 0.001);
  EXPECT_EQ(edge.grid.max_probability, 0.999);
}

TEST(SlamConfigIo, NotYamlIsAnErrorNamingTheFile) {
  for (const std::string text : {"grid: [0.05\n", "grid:\n  a: 1\n b: 2\n", "just words\n",
                                 "- a\n- list\n", "\"unterminated\n"}) {
    SCOPED_TRACE(text);
    EXPECT_TRUE(contains(parse_error(text), "my.yaml"));
  }
}

class SlamConfigFiles : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override {
    dir = fs::temp_directory_path() /
          ("nlocsm_slam_config_" +
           std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
};

TEST_F(SlamConfigFiles, ReadsAFileAndNamesItInErrors) {
  const fs::path good = dir / "slam.yaml", bad = dir / "bad.yaml";
  std::ofstream(good) << dump_slam_config(changed_config());
  expect_same_except(read_slam_config(good), changed_config());
  std::ofstream(bad) << "submaps:\n  nodes_per_submap: 0\n";
  EXPECT_TRUE(contains(error_of([&] { read_slam_config(bad); }), bad.string()));
  const fs::path missing = dir / "missing.yaml";
  EXPECT_TRUE(contains(error_of([&] { read_slam_config(missing); }), missing.string()));
}

}  // namespace
}  // namespace nlocsm::io
