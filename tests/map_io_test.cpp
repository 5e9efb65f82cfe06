#include "nlocsm/io/map_io.hpp"

#include <filesystem>
#include <fstream>
#include <functional>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace nlocsm::io {
namespace {

namespace fs = std::filesystem;

class MapIo : public ::testing::Test {
 protected:
  fs::path dir;
  void SetUp() override {
    dir = fs::temp_directory_path() /
          ("nlocsm_map_io_" +
           std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }
  void write(const std::string& name, const std::string& bytes) {
    std::ofstream(dir / name, std::ios::binary) << bytes;
  }
  std::string yaml(const std::string& extra = "negate: 0\n") {
    return "image: map.pgm\nresolution: 0.05\norigin: [-1.0, 2.0, 0.0]\n" + extra +
           "occupied_thresh: 0.65\nfree_thresh: 0.196\n";
  }
  // 3 x 2 image, row 0 at the top: 0 10 20 / 255 128 0.
  static std::string pgm() {
    std::string s = "P5\n# a comment\n3 2\n255\n";
    for (int v : {0, 10, 20, 255, 128, 0}) s += static_cast<char>(v);
    return s;
  }
};

TEST_F(MapIo, ReadsMapServerConvention) {
  write("map.pgm", pgm());
  write("map.yaml", yaml());
  const ProbabilityGrid g = load_map(dir / "map.yaml");
  EXPECT_EQ(g.width(), 3);
  EXPECT_EQ(g.height(), 2);
  EXPECT_DOUBLE_EQ(g.resolution(), 0.05);
  EXPECT_DOUBLE_EQ(g.origin().x(), -1.0);
  EXPECT_DOUBLE_EQ(g.origin().y(), 2.0);
  // Image row 1 (bottom) is grid row 0; p = (255 - v) / 255.
  EXPECT_EQ(g.raw({0, 0}), 0);
  EXPECT_EQ(g.raw({1, 0}), 127);
  EXPECT_EQ(g.raw({2, 0}), 255);
  EXPECT_EQ(g.raw({0, 1}), 255);
  EXPECT_EQ(g.raw({1, 1}), 245);
  EXPECT_EQ(g.raw({2, 1}), 235);
}

TEST_F(MapIo, NegateReadsValuesAsProbabilities) {
  write("map.pgm", pgm());
  write("map.yaml", yaml("negate: 1\n"));
  const ProbabilityGrid g = load_map(dir / "map.yaml");
  EXPECT_EQ(g.raw({0, 1}), 0);
  EXPECT_EQ(g.raw({1, 1}), 10);
}

TEST_F(MapIo, AsciiAndSixteenBitPgm) {
  const PgmImage a = parse_pgm("P2\n2 1\n15\n0 15\n");
  EXPECT_EQ(a.maxval, 15);
  EXPECT_EQ(a.pixels[1], 15);
  std::string b = "P5 1 1 65535\n";
  b += static_cast<char>(0x12);
  b += static_cast<char>(0x34);
  EXPECT_EQ(parse_pgm(b).pixels[0], 0x1234);
}

TEST_F(MapIo, ShippedMapsLoadWithTheirCellValues) {
  const fs::path yaml_path = fs::path(NLOCSM_SHARED_DIR) / "cases" / "synth-corner" / "map.yaml";
  if (!fs::exists(yaml_path)) GTEST_SKIP() << "no shared cases at " << yaml_path;
  const ProbabilityGrid g = load_map(yaml_path);
  EXPECT_EQ(g.width(), 200);
  EXPECT_EQ(g.height(), 320);
  EXPECT_NEAR(g.probability({1, 100}), 0.902, 0.002);  // the wall x = 0.075
  EXPECT_NEAR(g.probability({100, 100}), 0.098, 0.002);
}

void expect_error(const std::function<void()>& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no error; expected one mentioning '" << needle << "'";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST_F(MapIo, MalformedPgmGivesClearErrors) {
  expect_error([] { parse_pgm("P6\n1 1\n255\nabc"); }, "not a PGM");
  expect_error([] { parse_pgm(""); }, "not a PGM");
  expect_error([] { parse_pgm("P5\n3 2\n"); }, "missing maxval");
  expect_error([] { parse_pgm("P5\n3 x\n255\n"); }, "bad height");
  expect_error([] { parse_pgm("P5\n3 2\n255\nabc"); }, "truncated pixel data");
  expect_error([] { parse_pgm("P5\n0 2\n255\n"); }, "positive");
  expect_error([] { parse_pgm("P5\n99999999 2\n255\n"); }, "out of range");
  expect_error([] { parse_pgm("P2\n2 1\n10\n3 11\n"); }, "above maxval");
  expect_error([] { parse_pgm("P2\n2 1\n10\n3\n"); }, "truncated");
  expect_error([this] { read_pgm(dir / "none.pgm"); }, "cannot open");
}

TEST_F(MapIo, MalformedYamlGivesClearErrors) {
  write("map.pgm", pgm());
  auto with = [&](const std::string& text) {
    write("map.yaml", text);
    return [this] { load_map(dir / "map.yaml"); };
  };
  expect_error(with("image: map.pgm\nresolution: [1, 2\n"), "invalid YAML");
  expect_error(with("- a\n- b\n"), "expected a mapping");
  expect_error(with("resolution: 0.05\norigin: [0, 0, 0]\n"), "missing key 'image'");
  expect_error(with("image: map.pgm\norigin: [0, 0, 0]\n"), "missing key 'resolution'");
  expect_error(with("image: map.pgm\nresolution: fast\norigin: [0, 0, 0]\n"), "bad value");
  expect_error(with("image: map.pgm\nresolution: -1\norigin: [0, 0, 0]\n"),
               "resolution must be positive");
  expect_error(with("image: map.pgm\nresolution: .nan\norigin: [0, 0, 0]\n"),
               "resolution must be positive");
  expect_error(with("image: map.pgm\nresolution: 0.05\norigin: [0]\n"), "origin must be");
  expect_error(with("image: map.pgm\nresolution: 0.05\norigin: [0, 0, 0.5]\n"), "yaw");
  expect_error(with("image: map.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 3\n"), "negate");
  expect_error(with("image: other.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n"), "cannot open");
  expect_error([this] { load_map(dir / "absent.yaml"); }, "cannot open");
  write("map.pgm", "P5\n3 2\n255\n\x01");  // truncated image
  expect_error(with(yaml()), "truncated");
}

}  // namespace
}  // namespace nlocsm::io
