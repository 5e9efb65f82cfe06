// One frame on the gate-level netlist: a real scan matched on its map (a match-batch case) by
// ScanMatcher through the project's driver, once on the C++ model and once on the Verilated
// netlist through the project's RtlBus. Every register the driver reads (score, H, K, sum f^2,
// best offset, status, CYCLES) must be equal in both runs; the netlist's toggle counts go to a
// file for OpenSTA. With the match unit the map is uploaded by the scan line's match and the
// frame is the next line's (the map resident); without it, the scan line's match, map included.
//   asic_frame CASE_DIR SCAN_LINE CONFIG_NAME TOGGLES_OUT [PROFILE]   (prints one JSON object)

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "counted_netlist.hpp"
#include "nlocsm/accel/accelerator_model.hpp"
#include "nlocsm/accel/fixed_point_engine.hpp"
#include "nlocsm/io/map_io.hpp"
#include "nlocsm/io/match_batch_io.hpp"
#include "nlocsm/match_config.hpp"
#include "nlocsm/probability_grid.hpp"
#include "nlocsm/rtlsim/rtl_bus.hpp"
#include "nlocsm/rtlsim/rtl_configurations.hpp"
#include "nlocsm/scan_matcher.hpp"

namespace {

using namespace nlocsm;

// Every register read of the driver, in order: what the two runs must agree on.
class RecordingBus final : public accel::AcceleratorBus {
 public:
  explicit RecordingBus(std::unique_ptr<accel::AcceleratorBus> inner) : inner_(std::move(inner)) {}
  void write_register(std::uint32_t address, std::uint32_t value) override {
    inner_->write_register(address, value);
  }
  std::uint32_t read_register(std::uint32_t address) override {
    const std::uint32_t v = inner_->read_register(address);
    reads.emplace_back(address, v);
    return v;
  }
  std::uint64_t stream(accel::StreamChannel channel, std::span<const std::uint8_t> bytes) override {
    return inner_->stream(channel, bytes);
  }
  void wait_for_interrupt() override { inner_->wait_for_interrupt(); }
  std::vector<std::pair<std::uint32_t, std::uint32_t>> reads;

 private:
  std::unique_ptr<accel::AcceleratorBus> inner_;
};

struct Frame {
  MatchResult result;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> reads;  // every match's
  accel::CycleLedger ledger;                                    // the last match's
};

// The scans matched in order by one ScanMatcher; `before_last` runs before the last (the frame
// whose ledger is kept).
Frame run(std::unique_ptr<accel::AcceleratorBus> bus, const accel::AcceleratorConfig& config,
          const ProbabilityGrid& grid, const MatchConfig& mc, const std::vector<io::ScanRecord>& scans,
          const std::function<void()>& before_last) {
  auto recording = std::make_unique<RecordingBus>(std::move(bus));
  RecordingBus* rec = recording.get();
  auto engine = std::make_unique<accel::FixedPointEngine>(std::move(recording), config);
  accel::FixedPointEngine* e = engine.get();
  ScanMatcher matcher(grid, mc, std::move(engine));
  Frame f;
  for (std::size_t k = 0; k < scans.size(); ++k) {
    if (k + 1 == scans.size()) {
      before_last();
      e->driver().reset_ledger();
    }
    f.result = matcher.match(scans[k].points, scans[k].initial);
  }
  f.reads = rec->reads;
  f.ledger = e->driver().ledger();
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 5 && argc != 6) {
    std::cerr << "usage: asic_frame CASE_DIR SCAN_LINE CONFIG_NAME TOGGLES_OUT [PROFILE]\n";
    return 2;
  }
  const std::string dir = argv[1];
  const int line_no = std::stoi(argv[2]);
  const auto& configs = rtlsim::rtl_configurations();
  const accel::AcceleratorConfig config = configs.front().config;

  // The case as the project's match-batch tools read it: the profile (default paper) with
  // case.json's search settings, the scan line, the map.
  const std::string profile = argc == 6 ? argv[5] : "paper";
  const std::optional<MatchConfig> chosen = profile_by_name(profile);
  if (!chosen) {
    std::cerr << "asic_frame: unknown profile '" << profile << "'\n";
    return 2;
  }
  MatchConfig mc = *chosen;
  io::apply(io::read_case_settings(dir + "/case.json"), mc);
  // With the match unit the frame is a robot's steady state: the map is resident (it changes
  // once a submap), so the scan line warms it up and the next line is the frame, counted alone.
  // Without it the frame is the paper's: the map's upload and the match of the scan line.
  const bool resident = config.match_unit.enabled;
  std::vector<io::ScanRecord> scans;
  std::ifstream scan_file(dir + "/scans.jsonl");
  std::string line;
  for (int k = 1; std::getline(scan_file, line) && k <= line_no + (resident ? 1 : 0); ++k) {
    if (k >= line_no) scans.push_back(io::parse_scan_line(line));
  }
  if (scans.size() != (resident ? 2u : 1u)) {
    std::cerr << "asic_frame: " << dir << "/scans.jsonl has no line " << line_no + (resident ? 1 : 0) << "\n";
    return 2;
  }
  const ProbabilityGrid grid = io::load_map(dir + "/map.yaml");

  const Frame model = run(std::make_unique<accel::AcceleratorModel>(config), config, grid, mc, scans, [] {});
  const auto t0 = std::chrono::steady_clock::now();
  auto rtl = std::make_unique<rtlsim::RtlBus>(config);
  Vnlocsm_accel_netlist* netlist = Vnlocsm_accel_netlist::instance();
  netlist->counter().start();  // after the bus's reset
  const Frame gate = run(std::move(rtl), config, grid, mc, scans, [&] {
    if (resident) netlist->counter().start();  // the frame alone
  });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (resident && gate.ledger.map_transfers != 0) {
    std::cerr << "asic_frame: the map moved in the frame (line " << line_no + 1
              << "): it is not a resident-map frame; choose another --scan\n";
    return 2;
  }

  std::size_t first_difference = gate.reads.size() == model.reads.size() ? SIZE_MAX : std::min(gate.reads.size(), model.reads.size());
  for (std::size_t k = 0; k < std::min(gate.reads.size(), model.reads.size()); ++k) {
    if (gate.reads[k] != model.reads[k]) {
      first_difference = k;
      break;
    }
  }
  std::uint64_t cycles = 0;  // the last CYCLES lo/hi the driver read
  std::uint32_t lo = 0;
  for (const auto& [a, v] : gate.reads) {
    if (a == accel::reg::kCyclesLo) lo = v;
    if (a == accel::reg::kCyclesHi) cycles = (std::uint64_t{v} << 32) | lo;
  }
  // The bus (and the netlist) went away with the match; its counts did not.
  nlocsm::asic::ToggleCounter* counter = Vnlocsm_accel_netlist::finished();
  if (!counter) throw std::runtime_error("the netlist's toggle counts are missing");
  std::ofstream toggles(argv[4]);
  counter->write(toggles);
  const bool equal = first_difference == SIZE_MAX && gate.result.pose.x == model.result.pose.x &&
                     gate.result.pose.y == model.result.pose.y &&
                     gate.result.pose.theta == model.result.pose.theta &&
                     gate.ledger.total() == model.ledger.total();
  nlohmann::json out = {
      {"case", dir}, {"scan_line", line_no + (resident ? 1 : 0)},
      {"configuration", configs.front().name}, {"profile", profile},
      {"map_resident", resident},
      {"frame_map_transfers", gate.ledger.map_transfers},
      {"register_reads", gate.reads.size()}, {"model_register_reads", model.reads.size()},
      {"equal_to_model", equal},
      {"first_differing_read", first_difference == SIZE_MAX ? -1 : static_cast<long>(first_difference)},
      {"pose", {gate.result.pose.x, gate.result.pose.y, gate.result.pose.theta}},
      {"model_pose", {model.result.pose.x, model.result.pose.y, model.result.pose.theta}},
      {"score", gate.result.score}, {"iterations", gate.result.iterations},
      {"cycles_register", cycles}, {"ledger_clocks", gate.ledger.total()},
      {"model_ledger_clocks", model.ledger.total()},
      {"simulated_clocks", counter->clocks()}, {"simulation_seconds", seconds}};
  if (first_difference != SIZE_MAX) {
    // The reads up to the first difference, both sides: where to start looking.
    nlohmann::json trail = nlohmann::json::array();
    const std::size_t from = first_difference >= 4 ? first_difference - 4 : 0;
    for (std::size_t k = from; k <= first_difference; ++k) {
      nlohmann::json entry = {{"read", k}};
      if (k < gate.reads.size())
        entry["netlist"] = {gate.reads[k].first, gate.reads[k].second};
      if (k < model.reads.size())
        entry["model"] = {model.reads[k].first, model.reads[k].second};
      trail.push_back(entry);
    }
    out["reads_to_first_difference"] = trail;
  }
  std::cout << out.dump(1) << "\n";
  return equal ? 0 : 4;
}
