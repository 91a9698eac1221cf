#pragma once
// The warning for a microstructural model with the stress_dilatancy flow rule whose phi_cs allows no
// critical state (docs/models/stress_dilatancy.md, "Where dilatancy vanishes"): the one text of
// microplast-point (model and calibration files) and microplast-calibrate validate / run
// (calibration files). Needs microplast/support (format_g); material/core does not include it.
#include <numbers>
#include <string>

#include "microplast/flow/stress_dilatancy.hpp"
#include "microplast/support/format.hpp"

namespace microplast::flow {

/// "" when phi_cs_deg is below flow::StressDilatancy::critical_state_phi_cs_limit() (asin(1/3) =
/// 19.4712 deg), else "FILE: field 'FIELD': value 25 deg is not below 19.4712 deg, the largest
/// phi_cs for which ...: sheared, the model contracts without end" (both numbers with 17 digits
/// where 6 read the same). A warning, not an error: the docs state no bound. The caller checks
/// that the flow rule is stress_dilatancy and prints "warning: " + text.
inline std::string critical_state_warning(const std::string& file, const std::string& field, double phi_cs_deg) {
  const double limit = StressDilatancy::critical_state_phi_cs_limit() * 180.0 / std::numbers::pi;
  if (!(phi_cs_deg >= limit)) return "";
  const int digits = format_g(phi_cs_deg) == format_g(limit) ? 17 : 6;  // both printed apart
  return file + ": field '" + field + "': value " + format_g(phi_cs_deg, digits) + " deg is not below " +
         format_g(limit, digits) +
         " deg, the largest phi_cs for which the stress_dilatancy flow rule has a critical state "
         "(docs/models/stress_dilatancy.md, 'Where dilatancy vanishes'): sheared, the model contracts without end";
}

}  // namespace microplast::flow
