// libFuzzer entry point of the "scan_line" target (scan_line_target.hpp).

#include <cstddef>
#include <cstdint>

#include "scan_line_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return nlocsm::fuzz::fuzz_scan_line(data, size);
}
