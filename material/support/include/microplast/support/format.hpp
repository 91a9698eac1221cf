// Numbers in the project's messages: one formatter, so that "got 1e-07" and "(nan)" read the
// same in every program (until session 25 several files had their own copy).
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace microplast {

/// printf's %.<digits>g of v ("1e-07", "0.0025", "inf", "-inf"), and "nan" for any NaN
/// whatever its sign bit. 6 digits for messages; 17 round-trip a double.
inline std::string format_g(double v, int digits = 6) {
  if (std::isnan(v)) return "nan";
  char b[40];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

/// The shortest format_g (6 to 17 digits) that reads back as v: "1e-07", "0.813", "0.50000001",
/// "nan", for a value in a message that must not round (std::to_string's %f printed -1e-7 as
/// "-0.000000"; 6 digits print 0.50000001 as "0.5").
inline std::string format_exact(double v) {
  for (int digits = 6; digits < 17; ++digits) {
    const std::string s = format_g(v, digits);
    if (std::strtod(s.c_str(), nullptr) == v) return s;
  }
  return format_g(v, 17);
}

}  // namespace microplast
