// libFuzzer entry point of the "slam_config" target (slam_config_target.hpp).

#include <cstddef>
#include <cstdint>

#include "slam_config_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return nlocsm::fuzz::fuzz_slam_config(data, size);
}
