// libFuzzer entry point of the "case_settings" target (case_settings_target.hpp).

#include <cstddef>
#include <cstdint>

#include "case_settings_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return nlocsm::fuzz::fuzz_case_settings(data, size);
}
