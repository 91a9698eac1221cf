#pragma once
// Contact laws of the 2D DEM (paper section 1, Fig. 1, Table 1) as small
// stateless kernels: explicit arguments (overlap, relative velocities,
// history) in, forces out. No neighbour search, no particle storage here.
//
// Sign conventions (one contact between "i" and "j"):
//   n = unit vector from the centre of i to the centre of j,
//   t = (-n_y, n_x)  (n rotated +90 degrees),
//   closing_speed = -(v_j - v_i).n  (> 0 while the disks approach),
//   v_t = (v_j - v_i).t - omega_i r_i - omega_j r_j  (slip velocity of j's
//         contact point relative to i's, along t; invariant when i and j swap),
//   f_n >= 0 : normal force pushing j away from i (no tension),
//   f_t      : tangential force on j along t (on i: -f_t t).
// Torque on either disk from the tangential force: -r f_t.
#include <cmath>
#include <cstdint>

namespace microplast::dem {

/// Contact-law constants. 2D: stiffness in N/m per m thickness (= Pa),
/// dashpots in N s/m per m thickness.
struct ContactParams {
  double k_n = 9.0e9;         ///< normal spring (Table 1)
  double k_s = 3.0e8;         ///< tangential spring (Table 1)
  double friction = 0.28674538575880794;  ///< Coulomb coefficient tan(phi_mu), phi_mu = 16 deg
};

/// History carried by a contact from step to step.
struct ContactHistory {
  double tangential_spring = 0.0;  ///< elastic tangential force k_s * (accumulated slip), N/m
  std::uint32_t sliding = 0;       ///< 1 if the spring sat at the Coulomb limit this step
  std::uint32_t touching = 0;      ///< 1 while the disks overlap
};

struct ContactForce {
  double f_n = 0.0;  ///< normal force (>= 0)
  double f_t = 0.0;  ///< tangential force on j along t
};

/// Linear spring-dashpot normal law with incremental tangential spring capped
/// by Coulomb slip (Cundall & Strack 1979; paper Fig. 1):
///   f_n = max(0, k_n overlap + eta_n closing_speed)
///   S  <- S + k_s v_t dt ;  if |S| >= mu f_n : S = mu f_n sign(S), f_t = -S (sliding)
///                           else f_t = -S - eta_s v_t, capped at mu f_n
/// `eta_n`, `eta_s` are the dashpot coefficients of this pair (absolute, Table 1).
inline ContactForce linear_contact_force(double overlap, double closing_speed, double v_t,
                                         double eta_n, double eta_s, const ContactParams& p,
                                         double dt, ContactHistory& h) {
  ContactForce out;
  double fn = p.k_n * overlap + eta_n * closing_speed;
  fn = fn > 0.0 ? fn : 0.0;
  out.f_n = fn;
  double s = h.tangential_spring + p.k_s * v_t * dt;
  const double limit = p.friction * fn;
  if (std::fabs(s) >= limit) {
    s = std::copysign(limit, s);
    out.f_t = -s;
    h.sliding = 1;
  } else {
    double ft = -s - eta_s * v_t;
    if (std::fabs(ft) > limit) ft = std::copysign(limit, ft);
    out.f_t = ft;
    h.sliding = 0;
  }
  h.tangential_spring = s;
  h.touching = 1;
  return out;
}

/// The same law as linear_contact_force(), operation for operation (so the same
/// result to the last bit), written with selects instead of branches: both sides of
/// the Coulomb test and of the tangential-dashpot cap are computed and one is kept.
/// Inlined into a loop over a compact contact list, the compiler turns the selects
/// into masks and blends and vectorises the loop (2 contacts per SSE2 register);
/// the branchy form cannot be vectorised and mispredicts on every change between
/// sticking and sliding. Needs -fno-trapping-math to be if-converted (the speculated
/// arithmetic is harmless: it only ever produces values that are then discarded).
inline ContactForce linear_contact_force_select(double overlap, double closing_speed, double v_t,
                                                double eta_n, double eta_s, const ContactParams& p,
                                                double dt, ContactHistory& h) {
  double fn = p.k_n * overlap + eta_n * closing_speed;
  fn = fn > 0.0 ? fn : 0.0;
  const double s_trial = h.tangential_spring + p.k_s * v_t * dt;
  const double limit = p.friction * fn;
  const bool slide = std::fabs(s_trial) >= limit;
  const double s_capped = std::copysign(limit, s_trial);
  double ft_stick = -s_trial - eta_s * v_t;
  ft_stick = std::fabs(ft_stick) > limit ? std::copysign(limit, ft_stick) : ft_stick;
  const double s = slide ? s_capped : s_trial;
  h.tangential_spring = s;
  h.sliding = slide ? 1u : 0u;
  h.touching = 1;
  return ContactForce{fn, slide ? -s : ft_stick};
}

/// How the dashpot enters the velocity update.
///  explicit_: v' = v + dt F(x, v)/m (plain central differences; conditionally
///             stable, the multi-contact damping limit is ~ 2 m / (z eta)).
///  implicit : (m I + dt P)(v' - v) = dt F(x, v), P = sum over the disk's contacts of
///             eta_n n n^T + 2 eta_s t t^T (the tangential part only while the tangential
///             dashpot acts, i.e. not sliding); rotation: I + dt sum 2 eta_s r^2.
///             P is the disk's own (diagonal-block) share of the damping matrix C with
///             P >= C/2, so the damping part is unconditionally stable (backward Euler in
///             the disk's own velocity, the neighbours' velocities explicit). Equilibria
///             are unchanged (F = 0 at v = 0); accelerations along a dashpot see an
///             apparent mass m + dt eta (consistent, O(dt)); sliding is not slowed.
enum class DampingScheme { implicit, explicit_ };

/// Critical normalised step Omega = dt*omega of a damped oscillator
/// m x'' = -k x - c x' integrated with the central-difference update
/// (m + dt p)(v' - v) = dt (-k x - c v), x' = x + dt v', where zeta = c/(2 m omega),
/// zeta_p = p/(2 m omega). Stability (Jury conditions of the 2x2 amplification
/// matrix): Omega^2 < 4 + (8 zeta_p - 4 zeta) Omega and (zeta - 2 zeta_p) Omega < 1.
/// zeta_p = 0 gives the classical 2(sqrt(1+zeta^2) - zeta).
inline double critical_omega_dt(double zeta, double zeta_p) {
  const double b = 8.0 * zeta_p - 4.0 * zeta;
  double omega = 0.5 * (b + std::sqrt(b * b + 16.0));
  if (zeta > 2.0 * zeta_p) omega = std::fmin(omega, 1.0 / (zeta - 2.0 * zeta_p));
  return omega;
}

}  // namespace microplast::dem
