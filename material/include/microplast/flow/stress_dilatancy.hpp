#pragma once
// The microstructural stress-dilatancy of eqs. (2), (3), (5), (6)
// (derivation in docs/models/stress_dilatancy.md).
//
// On the mobilized plane (inclined at 45 + phi/2 to the major principal
// plane, sin phi = (s1 - s3)/(s1 + s3)):
//   eq. (2): tau/sigma_N = tan phi = tan(1.08 phibar_c)
//   eq. (6): phibar_c = thetabar + delta
//   eq. (3): -d eps_N/d gamma = tan(1.08 thetabar) = tan(phi - phi_cs),  phi_cs = 1.08 delta
//   eq. (5) (Mohr transformation of the strain increments, standard form):
//     d eps_N = (d eps_1 + d eps_3)/2 - (d eps_1 - d eps_3)/2 sin phi,
//     d gamma = (d eps_1 - d eps_3) cos phi
// give the ratio of volumetric to principal-difference plastic strain rate
//   D(phi) = d eps_v / (d eps_1 - d eps_3) = sin phi - 2 cos phi tan(phi - phi_cs).
// In (p, q) of the plane_2d set, with eps_q = (eps_1 - eps_3)/2 conjugate to
// q = s1 - s3 and sin phi = q/(2p):   m = (2 D(phi), 1).
// In the 3d set the same D is used with the triaxial-compression relation
// sin phi = 3 eta/(6 + eta) and eps_q = 2/3 (eps_1 - eps_3):  m = (1.5 D(phi), 1).
// The mobilized-plane dilatancy vanishes at phi = phi_cs; the volumetric
// rate vanishes where tan(phi - phi_cs) = tan(phi)/2, which has a solution
// only for phi_cs < 19.47 deg (= max over phi of phi - atan(tan(phi)/2)).
//
// Limit form at the tip q -> 0 (no mobilized plane when s1 = s3): the
// deviatoric component fades out below eta_fade,
//   m_q = eta / sqrt(eta^2 + eta_fade^2),
// so that isotropic loading gives isotropic plastic strain and the
// algorithmic tangent keeps a finite deviatoric stiffness
// 2G / (1 + G_q dlambda / (eta_fade p)) at q = 0 (with m_q = 1 there the
// cone vertex absorbs every small deviatoric strain: zero shear tangent and
// a non-unique strain under stress control). m_p = 2 D (D/eps_q ratio of
// eqs. 2-6) is kept, so the flow ratio is that of eqs. (2)-(6) times
// sqrt(1 + (eta_fade/eta)^2): relative change ~ (eta_fade/eta)^2 / 2
// (with eta_fade = 1e-3: < 5e-5 for eta > 0.1, < 5e-7 for eta > 1).
// eta_fade is the model parameter `eta_fade` (parameter table, calibration
// JSON key microstructural.eta_fade, optional; default default_eta_fade,
// chosen by the study in docs/models/stress_dilatancy.md). The smaller it is,
// the stiffer the rate equations near q = 0 (ratio ~ 1/eta_fade) and the
// softer the implicit shear tangent there.
#include <algorithm>
#include <cmath>

#include "microplast/flow/flow_rule.hpp"
#include "microplast/tensor/mandel.hpp"

namespace microplast::flow {

struct StressDilatancy {
  double phi_cs;  ///< radians: obliquity on the mobilized plane where -d eps_N/d gamma = 0 (= 1.08 delta)
  InvariantSet invariants;
  double eta_fade = default_eta_fade;  ///< stress ratio below which m_q fades to 0 (tip limit form)
  double tan_phi_cs = std::tan(phi_cs);
  static constexpr double max_sin_phi = 0.995;  ///< phi is capped below 90 deg (tension side)
  /// Default of the parameter eta_fade (docs/models/stress_dilatancy.md, "Choice of eta_fade").
  static constexpr double default_eta_fade = 1e-3;
  /// The largest phi_cs [rad] for which the volumetric rate vanishes somewhere (a critical state):
  /// max over phi of phi - atan(tan(phi)/2) = asin(1/3) = 19.4712 deg (docs/models/stress_dilatancy.md,
  /// "Where dilatancy vanishes"; the same D(phi) in both invariant sets). At or above it the
  /// model, sheared, contracts without end.
  static double critical_state_phi_cs_limit() { return std::asin(1.0 / 3.0); }

  /// D(phi) and dD/dphi from sin(phi), without trigonometric calls:
  /// tan(phi - phi_cs) = (tan phi - tan phi_cs)/(1 + tan phi tan phi_cs).
  void ratio(double sin_phi, double cos_phi, double& D, double& dD) const {
    const double tc = tan_phi_cs;
    const double tp = sin_phi / cos_phi;
    const double t = (tp - tc) / (1 + tp * tc);
    D = sin_phi - 2 * cos_phi * t;
    dD = cos_phi + 2 * sin_phi * t - 2 * cos_phi * (1 + t * t);
  }

  /// q/p of a mobilized friction angle phi in this invariant set.
  static double stress_ratio(double sin_phi, InvariantSet set) {
    return set == InvariantSet::plane_2d ? 2 * sin_phi : 6 * sin_phi / (3 - sin_phi);
  }
  /// The most dilative stress ratio: D(phi) decreases up to phi_min, where
  /// dD/dphi = 0, and rises again above it (D -> 1 as phi -> 90 deg: a
  /// formula artefact at sigma_1/sigma_3 > ~10, about 56 deg for phi_cs = 10 deg).
  /// The implicit scalar return searches below it.
  double most_dilative_stress_ratio() const {
    double lo = phi_cs, hi = std::asin(max_sin_phi);
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (lo + hi);
      double D, dD;
      ratio(std::sin(mid), std::cos(mid), D, dD);
      (dD < 0 ? lo : hi) = mid;
    }
    return stress_ratio(std::sin(0.5 * (lo + hi)), invariants);
  }

  Direction direction(double p, double q) const {
    Direction d;
    const double eta = q / p;
    double sin_phi, dsin_deta, factor;
    if (invariants == InvariantSet::plane_2d) {
      sin_phi = 0.5 * eta;
      dsin_deta = 0.5;
      factor = 2.0;
    } else {
      sin_phi = 3 * eta / (6 + eta);
      dsin_deta = 18 / ((6 + eta) * (6 + eta));
      factor = 1.5;
    }
    bool capped = false;
    if (sin_phi > max_sin_phi) {
      sin_phi = max_sin_phi;
      capped = true;
    }
    sin_phi = std::max(sin_phi, 0.0);
    const double cos_phi = std::sqrt(1 - sin_phi * sin_phi);
    double D, dD;
    ratio(sin_phi, cos_phi, D, dD);
    const double e2 = eta * eta + eta_fade * eta_fade;
    const double root = std::sqrt(e2);
    d.m << factor * D, eta / root;
    const double dmq_deta = eta_fade * eta_fade / (e2 * root);
    d.dm(1, 0) = dmq_deta * (-eta / p);
    d.dm(1, 1) = dmq_deta / p;
    if (!capped) {
      const double dphi_deta = dsin_deta / cos_phi;
      const double dmp_deta = factor * dD * dphi_deta;
      d.dm(0, 0) = dmp_deta * (-eta / p);
      d.dm(0, 1) = dmp_deta / p;
    }
    return d;
  }
};

}  // namespace microplast::flow
