// libFuzzer entry point of the "slam_state" target (slam_state_target.hpp), and its mutator.
//
// A state file's payload is zlib-compressed and checksummed: a mutation of its bytes almost
// never survives the CRC, and when it does it only breaks the zlib stream. So most mutations
// are made to the payload as the reader sees it: decompressed, mutated, compressed again and
// given a header with the right sizes and CRC. The payload starts with the configuration's
// YAML (a length, then the text), a third of the bytes of a small state: a mutation goes
// either to the YAML (its length kept right) or to the binary rest, so that most mutants still
// have a configuration that reads. The rest mutate the file's bytes as they are (the header's
// fields, truncation, the checksum). The target itself only reads the file.

#include <zlib.h>

#include <cstddef>
#include <cstdint>
#include <algorithm>
#include <cstring>
#include <random>
#include <string>

#include "slam_state_target.hpp"

extern "C" std::size_t LLVMFuzzerMutate(std::uint8_t* data, std::size_t size,
                                        std::size_t max_size);

namespace {

constexpr std::size_t kHeader = 32;
// The payloads of the seeds are a few hundred KB at most; more only slows every run.
constexpr std::size_t kMaxRaw = std::size_t{1} << 21;

/// The decompressed payload of a file that starts with the magic and whose stated size is
/// small, whatever its checksum; false when it does not decompress.
bool unpack(const std::uint8_t* data, std::size_t size, std::string& raw) {
  if (size < kHeader || std::memcmp(data, "NLOCSMST", 8) != 0) return false;
  std::uint64_t raw_size = 0;
  std::memcpy(&raw_size, data + 12, 8);
  if (raw_size > kMaxRaw) return false;
  raw.assign(static_cast<std::size_t>(raw_size), '\0');
  uLongf n = static_cast<uLongf>(raw_size);
  if (uncompress(reinterpret_cast<Bytef*>(raw.data()), &n, data + kHeader,
                 static_cast<uLong>(size - kHeader)) != Z_OK) {
    return false;
  }
  raw.resize(n);
  return true;
}

/// LLVMFuzzerMutate on `part`, with room to grow by an eighth.
void mutate(std::string& part, std::size_t limit) {
  const std::size_t before = part.size();
  part.resize(std::min(limit, before + 64 + before / 8));
  part.resize(LLVMFuzzerMutate(reinterpret_cast<std::uint8_t*>(part.data()), before, part.size()));
}

/// Mutates the YAML or the binary rest of a payload, or (when its YAML length does not hold)
/// all of it.
void mutate_payload(std::string& raw, std::minstd_rand& rng) {
  std::uint64_t yaml = 0;
  if (raw.size() >= 8) std::memcpy(&yaml, raw.data(), 8);
  if (raw.size() < 8 || yaml > raw.size() - 8) {
    mutate(raw, kMaxRaw);
    return;
  }
  std::string text = raw.substr(8, static_cast<std::size_t>(yaml));
  std::string rest = raw.substr(8 + static_cast<std::size_t>(yaml));
  if (rng() % 4 == 0) {
    mutate(text, 1 << 16);
  } else {
    mutate(rest, kMaxRaw);
  }
  const std::uint64_t n = text.size();
  raw.assign(reinterpret_cast<const char*>(&n), 8);
  raw += text;
  raw += rest;
}

/// A file of format `version` around `raw`, with the right sizes and checksum.
std::string pack(const std::string& raw, std::uint32_t version) {
  try {
    return nlocsm::io::frame_slam_state(raw, version);
  } catch (const std::runtime_error&) {
    return {};
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return nlocsm::fuzz::fuzz_slam_state(data, size);
}

extern "C" std::size_t LLVMFuzzerCustomMutator(std::uint8_t* data, std::size_t size,
                                               std::size_t max_size, unsigned int seed) {
  std::minstd_rand rng(seed);
  std::string raw;
  if (rng() % 8 != 0 && unpack(data, size, raw)) {
    mutate_payload(raw, rng);
    std::uint32_t version = 1;
    std::memcpy(&version, data + 8, 4);
    const std::string file = pack(raw, version);
    if (!file.empty() && file.size() <= max_size) {
      std::memcpy(data, file.data(), file.size());
      return file.size();
    }
  }
  return LLVMFuzzerMutate(data, size, max_size);
}
