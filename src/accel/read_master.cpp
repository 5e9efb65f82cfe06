#include "nlocsm/accel/read_master.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "nlocsm/accel/pipeline_timing.hpp"

namespace nlocsm::accel {
namespace {

constexpr std::uint64_t kPage = 4096;

std::string hex(std::uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "0x%llx", static_cast<unsigned long long>(v));
  return buf;
}

}  // namespace

void SystemMemory::write(std::uint64_t address, std::span<const std::uint8_t> bytes) {
  if (address > size_ || bytes.size() > size_ - address) {
    throw std::out_of_range("system memory: " + std::to_string(bytes.size()) + " bytes at " +
                            hex(address) + " do not fit below " + hex(size_));
  }
  // Page by page.
  for (std::size_t k = 0; k < bytes.size();) {
    const std::uint64_t a = address + k;
    const std::size_t in_page = static_cast<std::size_t>(kPage - a % kPage);
    const std::size_t n = std::min(in_page, bytes.size() - k);
    std::vector<std::uint8_t>& page = pages_[a / kPage];
    if (page.empty()) page.assign(kPage, 0);
    std::copy_n(bytes.begin() + static_cast<std::ptrdiff_t>(k), n,
                page.begin() + static_cast<std::ptrdiff_t>(a % kPage));
    k += n;
  }
}

std::uint8_t SystemMemory::byte(std::uint64_t address) const {
  std::uint8_t b = 0;
  read(address, {&b, 1});
  return b;
}

void SystemMemory::read(std::uint64_t address, std::span<std::uint8_t> out) const {
  // Page by page; unwritten pages and bytes at or beyond the size read 0.
  for (std::size_t k = 0; k < out.size();) {
    const std::uint64_t a = address + k;
    const std::size_t in_page = static_cast<std::size_t>(kPage - a % kPage);
    const std::size_t n = std::min(in_page, out.size() - k);
    const auto dst = out.begin() + static_cast<std::ptrdiff_t>(k);
    const auto it = a >= size_ ? pages_.end() : pages_.find(a / kPage);
    if (it == pages_.end()) {
      std::fill_n(dst, n, std::uint8_t{0});
    } else {
      const std::uint64_t offset = a % kPage;
      // The page's bytes below the size; the rest of the page lies beyond it.
      const std::size_t valid = static_cast<std::size_t>(std::min<std::uint64_t>(n, size_ - a));
      std::copy_n(it->second.begin() + static_cast<std::ptrdiff_t>(offset), valid, dst);
      std::fill_n(dst + static_cast<std::ptrdiff_t>(valid), n - valid, std::uint8_t{0});
    }
    k += n;
  }
}

void SystemMemory::fail(std::uint64_t address, std::uint64_t length) {
  failures_.emplace_back(address, address + length);
}

std::uint32_t SystemMemory::response(std::uint64_t address, std::uint64_t length) const {
  if (address >= size_ || length > size_ - address) return kRespDecErr;
  for (const auto& [b, e] : failures_) {
    if (address < e && b < address + length) return kRespSlvErr;
  }
  return kRespOkay;
}

void validate(const FetchConfig& fetch) {
  auto refuse = [](const std::string& what) {
    throw std::invalid_argument("accelerator fetch configuration: " + what);
  };
  if (fetch.data_bits != 32 && fetch.data_bits != 64) {
    refuse("data_bits (M_AXI_DATA_W) must be 32 or 64, not " + std::to_string(fetch.data_bits));
  }
  if (fetch.max_burst < 1 || fetch.max_burst > 256) {
    refuse("max_burst (M_AXI_MAX_BURST) must be 1 to 256 beats, not " +
           std::to_string(fetch.max_burst));
  }
  if (fetch.address_bits < 13 || fetch.address_bits > 64) {
    refuse("address_bits (M_AXI_ADDR_W) must be 13 to 64, not " +
           std::to_string(fetch.address_bits));
  }
  if (fetch.memory_latency_cycles < 0) {
    refuse("memory_latency_cycles must be >= 0, not " +
           std::to_string(fetch.memory_latency_cycles));
  }
}

std::uint64_t local_memory_bytes(const AcceleratorConfig& config, StreamChannel channel) {
  return channel == StreamChannel::kMap ? config.memory.map_bytes
                                        : 8 * std::uint64_t{config.memory.scan_points};
}

std::string fetch_refusal(const AcceleratorConfig& config, StreamChannel channel,
                          std::uint64_t address, std::uint64_t length) {
  const std::uint64_t capacity = local_memory_bytes(config, channel);
  const int bits = config.fetch.address_bits;
  const char* what = channel == StreamChannel::kMap ? "map" : "scan";
  if (address % 4 != 0)
    return std::string(what) + " address " + hex(address) + " is not a multiple of 4";
  if (length > capacity) {
    return std::string(what) + " length " + std::to_string(length) + " exceeds the memory's " +
           std::to_string(capacity) + " bytes";
  }
  if (bits < 64 && address + length > (std::uint64_t{1} << bits)) {
    return std::string(what) + " buffer " + hex(address) + " + " + std::to_string(length) +
           " ends beyond the " + std::to_string(bits) + "-bit address space";
  }
  return "";
}

FetchedBytes fetch_bytes(const AcceleratorConfig& config, const SystemMemory& memory,
                         std::uint64_t address, std::uint64_t length) {
  const std::uint64_t beat = static_cast<std::uint64_t>(config.fetch.data_bits / 8);
  FetchedBytes out;
  // The beats the master reads (fetch_bursts: none for a zero length): one of them answering
  // an error is a burst's range answering one.
  for (const Burst& b : fetch_bursts(config, address, length)) {
    if (memory.response(b.address, static_cast<std::uint64_t>(b.beats) * beat) != kRespOkay) {
      out.error = true;
    }
  }
  out.bytes.resize(length);
  memory.read(address, out.bytes);
  return out;
}

std::vector<Burst> fetch_bursts(const AcceleratorConfig& config, std::uint64_t address,
                                std::uint64_t length) {
  validate(config.fetch);
  const std::uint64_t beat = static_cast<std::uint64_t>(config.fetch.data_bits / 8);
  std::vector<Burst> v;
  std::uint64_t a = address / beat * beat;
  std::uint64_t left = length == 0 ? 0 : (address + length - a + beat - 1) / beat;
  while (left > 0) {
    const std::uint64_t n = std::min(
        {left, static_cast<std::uint64_t>(config.fetch.max_burst), (kPage - a % kPage) / beat});
    v.push_back({a, static_cast<int>(n)});
    a += n * beat;
    left -= n;
  }
  return v;
}

std::uint64_t estimated_fetch_cycles(const AcceleratorConfig& config, std::uint64_t length) {
  const std::uint64_t bursts = fetch_bursts(config, 0, length).size();
  return static_cast<std::uint64_t>(config.fetch.memory_latency_cycles) + bursts +
         std::max<std::uint64_t>(1, (length + 3) / 4);
}

std::array<std::uint32_t, 7> build_registers(const AcceleratorConfig& config) {
  const DatapathConfig& d = config.datapath;
  const FetchConfig& f = config.fetch;
  auto b = [](int v, int byte) { return (static_cast<std::uint32_t>(v) & 0xFFu) << (8 * byte); };
  const int interval = effective_interval(config.timing);
  return {
      b(d.sincos_bits, 0) | b(d.cordic_iterations, 1) | b(d.angle_bits(), 2) | b(interval, 3),
      b(d.coordinate_int, 0) | b(d.coordinate_frac, 1) | b(d.value_int, 2) | b(d.weight_frac, 3),
      b(d.value_frac, 0) | b(d.gradient_frac, 1) | b(d.residual_frac, 2) | b(d.jacobian_int, 3),
      b(d.jacobian_frac, 0) | b(d.accumulator_int, 1) | b(d.accumulator_frac, 2),
      config.memory.map_bytes,
      config.memory.scan_points,
      (f.read_master ? reg::kFeatureReadMaster | b(f.data_bits, 1) | b(f.address_bits, 2) |
                           b(f.max_burst - 1, 3)
                     : 0u) |
          (config.timing.registered_products ? reg::kFeatureRegisteredProducts : 0u) |
          (config.match_unit.enabled ? reg::kFeatureMatchUnit : 0u)};
}

std::string build_mismatch(const AcceleratorConfig& config, std::uint32_t id, std::uint32_t version,
                           const std::array<std::uint32_t, 7>& read) {
  if (id != reg::kIdValue) {
    return "the ID register reads " + hex(id) + ", not " + hex(reg::kIdValue) +
           " (\"NLCS\"): no NLO-CSM accelerator at this bus";
  }
  if (version >> 16 != reg::kVersionValue >> 16) {
    return "register map version " + std::to_string(version >> 16) + "." +
           std::to_string(version & 0xFFFFu) + ", the driver knows " +
           std::to_string(reg::kVersionValue >> 16) + ".x";
  }
  // Field names: four bytes of each PARAM register, then MAP_BYTES, SCAN_POINTS, FEATURES.
  static const char* const kFields[4][4] = {
      {"SINCOS_BITS", "CORDIC_ITERATIONS", "ANGLE_FRAC", "INITIATION_INTERVAL"},
      {"COORD_INT", "COORD_FRAC", "VALUE_INT", "WEIGHT_FRAC"},
      {"VALUE_FRAC", "GRADIENT_FRAC", "RESIDUAL_FRAC", "JACOBIAN_INT"},
      {"JACOBIAN_FRAC", "ACCUMULATOR_INT", "ACCUMULATOR_FRAC", "PARAM3[31:24]"}};
  static const char* const kFeatureFields[4] = {"read master and registered products bits",
                                                "M_AXI_DATA_W", "M_AXI_ADDR_W",
                                                "M_AXI_MAX_BURST - 1"};
  const std::array<std::uint32_t, 7> want = build_registers(config);
  std::string diff;
  auto add = [&](const std::string& name, std::uint32_t have, std::uint32_t wanted) {
    diff += (diff.empty() ? "" : "; ") + name + ": the hardware has " + std::to_string(have) +
            ", the driver's configuration " + std::to_string(wanted);
  };
  for (int r = 0; r < 7; ++r) {
    if (read[r] == want[r]) continue;
    if (r == 4) {
      add("MAP_BYTES", read[r], want[r]);
    } else if (r == 5) {
      add("SCAN_POINTS", read[r], want[r]);
    } else {
      for (int k = 0; k < 4; ++k) {
        const std::uint32_t h = (read[r] >> (8 * k)) & 0xFFu, w = (want[r] >> (8 * k)) & 0xFFu;
        if (h != w) add(r < 4 ? kFields[r][k] : kFeatureFields[k], h, w);
      }
    }
  }
  return diff;
}

}  // namespace nlocsm::accel
