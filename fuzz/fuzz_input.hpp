#pragma once
// Typed values read off the front of a fuzzer's bytes. Past the end every byte reads as 0, so
// that any input, even an empty one, is a complete one (0 means "keep the default" wherever a
// target asks for an optional override).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <limits>
#include <numbers>
#include <string>

namespace nlocsm::fuzz {

class FuzzInput {
 public:
  FuzzInput(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  std::size_t remaining() const { return size_ - pos_; }

  std::uint8_t byte() { return pos_ < size_ ? data_[pos_++] : std::uint8_t{0}; }

  /// sizeof(T) bytes as T (little-endian on the machines we run on), zero-filled past the end.
  template <class T>
  T raw() {
    unsigned char bytes[sizeof(T)] = {};
    const std::size_t n = std::min(sizeof(T), remaining());
    if (n > 0) std::memcpy(bytes, data_ + pos_, n);
    pos_ += n;
    T v;
    std::memcpy(&v, bytes, sizeof(T));
    return v;
  }

  bool flag() { return (byte() & 1u) != 0; }

  /// One of `count` choices (count >= 1).
  int choice(int count) { return byte() % count; }

  /// A double as its tag byte says: a value from the table of edge cases (tag % 4 == 0), a
  /// float (1), any double bit pattern (2) or a small multiple of 1/8 in [-16, 16) (3).
  double real() {
    const std::uint8_t tag = byte();
    switch (tag % 4) {
      case 0:
        return kSpecials[(tag / 4) % kSpecialCount];
      case 1:
        return static_cast<double>(raw<float>());
      case 2:
        return raw<double>();
      default:
        return static_cast<double>(static_cast<std::int8_t>(byte())) / 8.0;
    }
  }

  /// An int: a small signed one (tag even) or any 32-bit pattern (odd).
  int integer() {
    if (byte() % 2 == 0) return static_cast<std::int8_t>(byte());
    return raw<std::int32_t>();
  }

  /// A size: 0..255 (tag even) or any 64-bit pattern (odd).
  std::size_t size() {
    if (byte() % 2 == 0) return byte();
    return static_cast<std::size_t>(raw<std::uint64_t>());
  }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  // The bounds validate() checks, just inside and outside, and values that break arithmetic.
  // clang-format off
  static constexpr double kSpecials[] = {
      0.0, -0.0, 1.0, -1.0, 0.5, 2.0, 1e-5, 0.99999e-5, 1e-4, 1e-3,
      0.005, 0.0175, 0.05, 0.1, 0.25, 3.2, 3.2000000000000006, std::numbers::pi, -std::numbers::pi,
      2.0 * std::numbers::pi, 10.0, 50.0, 50.00000000000001, 100.0, 1000.0, 10000.0, 1e6, 1e9,
      1e15, 1e30, 1e300, std::numeric_limits<double>::max(), -std::numeric_limits<double>::max(),
      std::numeric_limits<double>::min(), std::numeric_limits<double>::denorm_min(),
      std::numeric_limits<double>::epsilon(), std::numeric_limits<double>::quiet_NaN(), kInf,
      -kInf, 0.999};
  // clang-format on
  static constexpr std::size_t kSpecialCount = std::size(kSpecials);

  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

/// The fuzzer's bytes as text (readers of files take std::string).
inline std::string as_text(const std::uint8_t* data, std::size_t size) {
  return size == 0 ? std::string() : std::string(reinterpret_cast<const char*>(data), size);
}

}  // namespace nlocsm::fuzz
