// libFuzzer entry point of the "map" target (map_target.hpp).

#include <cstddef>
#include <cstdint>

#include "map_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return nlocsm::fuzz::fuzz_map(data, size);
}
