// Numbers in the project's messages: one formatter, so that "got 1e-07" and "(nan)" read the
// same in every program (until session 25 several files had their own copy).
#pragma once

#include <cmath>
#include <cstdio>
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

}  // namespace microplast
