#include "biotrack/core/number.h"

#include <charconv>
#include <cmath>
#include <limits>
#include <system_error>

namespace biotrack {

bool ParseNumber(std::string_view s, double* out) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (s == ".nan" || s == ".NaN" || s == ".NAN") {
    *out = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  std::string_view body = s;
  bool negative = false;
  if (!body.empty() && (body[0] == '+' || body[0] == '-')) {
    negative = body[0] == '-';
    body.remove_prefix(1);
  }
  if (body == ".inf" || body == ".Inf" || body == ".INF") {
    *out = negative ? -kInf : kInf;
    return true;
  }
  // from_chars takes a leading '-' itself but not a '+'; a second sign is not a number.
  if (body.empty() || body[0] == '+' || body[0] == '-') return false;
  const char* b = negative ? s.data() : body.data();
  const char* e = s.data() + s.size();
  double x = 0;
  const auto [ptr, ec] = std::from_chars(b, e, x);
  if (ptr != e) return false;
  if (ec == std::errc::result_out_of_range) {
    // Overflow or underflow: a negative exponent, or no exponent and only zeros before the
    // point, means the number is too small.
    const std::string_view::size_type exp = body.find_first_of("eE");
    const bool tiny =
        exp != std::string_view::npos
            ? (exp + 1 < body.size() && body[exp + 1] == '-')
            : body.find_first_not_of("0.") == std::string_view::npos ||
                  body.substr(0, body.find('.')).find_first_not_of('0') == std::string_view::npos;
    *out = tiny ? (negative ? -0.0 : 0.0) : (negative ? -kInf : kInf);
    return true;
  }
  if (ec != std::errc()) return false;
  *out = x;
  return true;
}

}  // namespace biotrack
