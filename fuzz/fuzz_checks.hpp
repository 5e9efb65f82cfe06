#pragma once
// What the targets call a finding, and the one kind of failure a reader may report instead.
//
// A target throws Finding when an invariant breaks. Under libFuzzer the exception escapes
// LLVMFuzzerTestOneInput, std::terminate prints its message and aborts, and libFuzzer keeps the
// input as a crash; the regression test sees the same exception through EXPECT_NO_THROW.

#include <cstdlib>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <typeinfo>

#include <cxxabi.h>

namespace nlocsm::fuzz {

/// The readable name of an exception's type (typeid names are mangled).
inline std::string type_name(const std::type_info& type) {
  int status = 0;
  char* readable = abi::__cxa_demangle(type.name(), nullptr, nullptr, &status);
  std::string out = status == 0 && readable ? readable : type.name();
  std::free(readable);
  return out;
}

class Finding : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

[[noreturn]] inline void finding(const std::string& what) {
  throw Finding("fuzz finding: " + what);
}

inline void check(bool ok, const char* what) {
  if (!ok) finding(what);
}

/// theta in (-pi, pi], as MatchResult and the readers promise.
inline bool normalized_angle(double theta) {
  return theta > -std::numbers::pi && theta <= std::numbers::pi;
}

/// Runs `read`. Returns nothing when it returns, and the message when it throws the clear
/// error a reader may throw: exactly std::runtime_error or std::invalid_argument (not a
/// subclass such as a YAML or stream exception leaking through), with a message that starts
/// with `source` (the file name a reader promises to name; empty: any non-empty message).
/// Other exceptions pass through: they are findings.
template <class Read>
std::optional<std::string> reader_error(Read&& read, std::string_view source = {}) {
  auto clear = [&](const std::exception& e, const std::type_info& expected) {
    const std::string what = e.what();
    if (typeid(e) != expected) {
      finding("a reader let an exception of type " + type_name(typeid(e)) + " through: " + what);
    }
    if (what.empty() || what.substr(0, source.size()) != source) {
      finding("a reader's error does not name '" + std::string(source) + "': '" + what + "'");
    }
    return what;
  };
  try {
    read();
  } catch (const std::invalid_argument& e) {
    return clear(e, typeid(std::invalid_argument));
  } catch (const std::runtime_error& e) {
    return clear(e, typeid(std::runtime_error));
  }
  return std::nullopt;
}

/// Runs `step`, which must not throw at all; what it throws becomes a Finding saying `what`.
template <class Step>
void must_not_throw(const char* what, Step&& step) {
  try {
    step();
  } catch (const Finding&) {
    throw;
  } catch (const std::exception& e) {
    finding(std::string(what) + " threw " + type_name(typeid(e)) + ": " + e.what());
  }
}

}  // namespace nlocsm::fuzz
