#pragma once
// Count options (--samples, --batch, --sample, --threads, --seeds, ...) checked as typed.

#include <CLI/CLI.hpp>
#include <charconv>
#include <cstdint>
#include <string>

namespace biotrack::app {

/// A whole number in [0, max] as typed: "-1" is refused with the text the user typed, where
/// CLI11's unsigned conversion would wrap it around to 18446744073709551615.
inline CLI::Validator CountValidator(std::uint64_t max = UINT64_MAX) {
  return CLI::Validator(
      [max](std::string& s) {
        std::uint64_t v = 0;
        const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
        if (s.empty() || ec != std::errc() || end != s.data() + s.size() || v > max)
          return "expected a whole number in [0, " + std::to_string(max) + "], found '" + s + "'";
        return std::string();
      },
      "");
}

}  // namespace biotrack::app
