// A linear-elastic UMAT with the Abaqus signature, for testing the FE host
// (microplast-fe-biaxial) against analytic homogeneous answers, independent
// of the project's material library.
//
//   PROPS(1) = E [Pa], PROPS(2) = nu, PROPS(3) = largest allowed norm of
//   DSTRAN (0: no limit). If |DSTRAN|_inf exceeds PROPS(3) the routine asks
//   the host for a smaller increment with PNEWDT = 0.5 * PROPS(3)/|DSTRAN|
//   (at least 0.1), exactly as a return map that failed would.
//   STATEV(1) accumulates the volumetric strain increments; a host that keeps
//   the history of converged increments only ends with STATEV(1) equal to
//   the total volumetric strain tr(STRAN + DSTRAN).
//
// Tension positive, Voigt order 11, 22, 33, 12, 13, 23, engineering shear.
#include <algorithm>
#include <cmath>
#include <cstddef>

extern "C" void umat_(double* stress, double* statev, double* ddsdde, double* sse, double* spd,
                      double* scd, double* rpl, double* ddsddt, double* drplde, double* drpldt,
                      const double* stran, const double* dstran, const double* time,
                      const double* dtime, const double* temp, const double* dtemp,
                      const double* predef, const double* dpred, const char* cmname,
                      const int* ndi, const int* nshr, const int* ntens, const int* nstatv,
                      const double* props, const int* nprops, const double* coords,
                      const double* drot, double* pnewdt, const double* celent,
                      const double* dfgrd0, const double* dfgrd1, const int* noel,
                      const int* npt, const int* layer, const int* kspt, const int* kstep,
                      int* kinc, std::size_t cmname_length) {
  (void)sse; (void)spd; (void)scd; (void)rpl; (void)ddsddt; (void)drplde; (void)drpldt;
  (void)stran; (void)time; (void)dtime; (void)temp; (void)dtemp; (void)predef; (void)dpred;
  (void)cmname; (void)coords; (void)drot; (void)celent; (void)dfgrd0; (void)dfgrd1;
  (void)noel; (void)npt; (void)layer; (void)kspt; (void)kstep; (void)kinc;
  (void)cmname_length;
  const int n = *ntens, nd = *ndi;
  const double E = props[0], nu = *nprops > 1 ? props[1] : 0.0;
  const double max_increment = *nprops > 2 ? props[2] : 0.0;
  const double lambda = E * nu / ((1 + nu) * (1 - 2 * nu)), mu = E / (2 * (1 + nu));

  double largest = 0;
  for (int i = 0; i < n; ++i) largest = std::max(largest, std::abs(dstran[i]));
  if (max_increment > 0 && largest > max_increment) {
    *pnewdt = std::max(0.1, 0.5 * max_increment / largest);
    return;  // the host must discard this call
  }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      double d = 0;
      if (i < nd && j < nd) d = lambda + (i == j ? 2 * mu : 0.0);
      else if (i == j) d = mu;  // engineering shear: sigma_12 = mu * gamma_12
      ddsdde[i + j * n] = d;    // Fortran column-major DDSDDE(i, j)
    }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) stress[i] += ddsdde[i + j * n] * dstran[j];
  if (*nstatv > 0) {
    double dev = 0;
    for (int i = 0; i < nd; ++i) dev += dstran[i];
    statev[0] += dev;
  }
}
