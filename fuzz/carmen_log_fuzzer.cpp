// libFuzzer entry point of the "carmen_log" target (carmen_log_target.hpp).

#include <cstddef>
#include <cstdint>

#include "carmen_log_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return nlocsm::fuzz::fuzz_carmen_log(data, size);
}
