#pragma once
// Target "case_settings": case.json. An accepted file must give exactly the values it holds
// (no number silently cut to fit), and settings that make a valid config build a matcher.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "fuzz_checks.hpp"
#include "fuzz_input.hpp"
#include "nlocsm/io/match_batch_io.hpp"
#include "nlocsm/scan_matcher.hpp"

namespace nlocsm::fuzz {

/// Whether the JSON integer `v` is `x` (an unsigned one above INT64_MAX is none).
inline bool json_integer_is(const nlohmann::json& v, long long x) {
  if (v.is_number_unsigned())
    return x >= 0 && v.get<std::uint64_t>() == static_cast<std::uint64_t>(x);
  return v.get<std::int64_t>() == x;
}

inline int fuzz_case_settings(const std::uint8_t* data, std::size_t size) {
  const std::string text = as_text(data, size);
  io::CaseSettings settings;
  if (reader_error([&] { settings = io::parse_case_settings(text, "case.json"); }, "case.json")) {
    return 0;
  }
  // The reader accepted the text, so it is a JSON object: compare with what it holds.
  const nlohmann::json j = nlohmann::json::parse(text);
  auto same_real = [&](const char* key, const std::optional<double>& value) {
    check(j.contains(key) == value.has_value(), "parse_case_settings lost or invented a key");
    if (value) check(j[key].get<double>() == *value, "parse_case_settings changed a number");
  };
  same_real("linear_window_m", settings.linear_window_m);
  same_real("angular_window_rad", settings.angular_window_rad);
  same_real("angular_step_rad", settings.angular_step_rad);
  check(j.contains("pool_factor") == settings.pool_factor.has_value(),
        "parse_case_settings lost or invented pool_factor");
  if (settings.pool_factor) {
    check(json_integer_is(j["pool_factor"], *settings.pool_factor),
          "parse_case_settings cut pool_factor to fit an int");
  }
  check(j.contains("max_points") == settings.max_points.has_value(),
        "parse_case_settings lost or invented max_points");
  if (settings.max_points) {
    check(j["max_points"].get<std::uint64_t>() == *settings.max_points,
          "parse_case_settings changed max_points");
  }

  for (MatchConfig config : {default_profile(), paper_profile()}) {
    io::apply(settings, config);
    if (validate(config)) continue;
    must_not_throw("ScanMatcher on a config validate() accepts", [&] { ScanMatcher m(config); });
  }
  return 0;
}

}  // namespace nlocsm::fuzz
