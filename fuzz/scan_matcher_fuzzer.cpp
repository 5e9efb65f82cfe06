// libFuzzer entry point of the "scan_matcher" target (scan_matcher_target.hpp).

#include <cstddef>
#include <cstdint>

#include "scan_matcher_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return nlocsm::fuzz::fuzz_scan_matcher(data, size);
}
