// Checks for the programs' numeric flags, with messages a user can read:
// CLI11's NonNegativeNumber says "Value -1 not in range 0.000000 to
// 17976931348623157...000000" (a 300-digit bound). For the programs only:
// this header needs CLI11, which the libraries do not link.
#pragma once

#include <cmath>
#include <string>

#include <CLI/CLI.hpp>

namespace stance::cli {

namespace detail {
inline CLI::Validator NumberCheck(bool zero_ok) {
  return CLI::Validator(
      [zero_ok](std::string& text) -> std::string {
        double value = 0.0;
        if (!CLI::detail::lexical_cast(text, value)) return "'" + text + "' is not a number";
        if (!std::isfinite(value)) return "'" + text + "' is not a finite number";
        if (zero_ok ? value < 0.0 : value <= 0.0) {
          return text + " is " + (zero_ok ? "negative (it must be >= 0)" : "not positive (it must be > 0)");
        }
        return {};
      },
      zero_ok ? "NONNEGATIVE" : "POSITIVE", zero_ok ? "NONNEGATIVE" : "POSITIVE");
}
}  // namespace detail

/// A finite number ≥ 0.
inline CLI::Validator NonNegative() { return detail::NumberCheck(true); }
/// A finite number > 0.
inline CLI::Validator Positive() { return detail::NumberCheck(false); }

}  // namespace stance::cli
