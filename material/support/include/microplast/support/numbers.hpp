#pragma once
// Whole numbers read as doubles (CSV cells, header comments, dump columns): ids and counts.
#include <cmath>

namespace microplast {

/// 2^53: every integer of smaller magnitude is a double exactly, so an id read as a double converts to a
/// 64-bit integer without loss; the conversion of a double beyond the integer's range is undefined behaviour.
inline constexpr double kExactIntegerLimit = 9007199254740992.0;

/// v is an integer in [lo, hi] (finite; NaN is none). With the defaults: any integer a double holds exactly.
inline bool is_whole_number(double v, double lo = -kExactIntegerLimit, double hi = kExactIntegerLimit) {
  return std::isfinite(v) && std::floor(v) == v && v >= lo && v <= hi;
}

}  // namespace microplast
