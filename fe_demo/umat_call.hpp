// The Abaqus/Standard UMAT as an outside code calls it, in fe_demo's plane-strain embedding: the
// signature of `umat_` (C linkage, every argument by pointer, the hidden length of CMNAME last:
// size_t, as gfortran >= 8 passes it; an `int` callee reads the same low bytes on x86-64), and one
// call with NDI = 3, NSHR = 1, NTENS = 4 (eps11, eps22, eps33 = 0, gamma12), DROT and DFGRD0/1 the
// identity, no temperature or predefined fields. Shared by microplast-fe-biaxial (the host's
// calls, the initial-state check, the perturbation tangent) and microplast-fe-umat-replay, so the
// embedding is written once (until session 40, four copies of the 37-argument call).
#pragma once

#include <cstddef>
#include <string>

namespace microplast::fe
{
  using UmatFunction = void (*)(double *stress, double *statev, double *ddsdde, double *sse,
                                double *spd, double *scd, double *rpl, double *ddsddt,
                                double *drplde, double *drpldt, const double *stran,
                                const double *dstran, const double *time, const double *dtime,
                                const double *temp, const double *dtemp, const double *predef,
                                const double *dpred, const char *cmname, const int *ndi,
                                const int *nshr, const int *ntens, const int *nstatv,
                                const double *props, const int *nprops, const double *coords,
                                const double *drot, double *pnewdt, const double *celent,
                                const double *dfgrd0, const double *dfgrd1, const int *noel,
                                const int *npt, const int *layer, const int *kspt,
                                const int *kstep, int *kinc, std::size_t cmname_length);

  // What differs between calls. STRESS, STATEV and DDSDDE (4 x 4, column-major) are in-out / out
  // arrays of the caller; STRAN and DSTRAN hold NTENS = 4 values; TIME(1) = TIME(2) = t_start.
  struct PlaneStrainUmatCall
  {
    double       *stress = nullptr;
    double       *statev = nullptr;
    double       *ddsdde = nullptr;
    const double *stran  = nullptr;
    const double *dstran = nullptr;
    double        t_start = 0, dtime = 1;
    const double *props  = nullptr;
    int           nprops = 0, nstatv = 0;
    const char   *cmname = "";
    std::size_t   cmname_length = 0;
    double        coords[3] = {0, 0, 0};
    double        celent = 1;
    int           noel = 1, npt = 1, kstep = 1, kinc = 1;
  };

  // Calls `umat` once and returns PNEWDT (1e30 going in: a UMAT that does not touch it asks for no
  // cut). SSE, SPD and SCD go in as 0 and are not kept: the host does not carry the energies per
  // point (its plastic work comes from STATEV), so a UMAT that adds to them sees only this call's share.
  inline double call_plane_strain(UmatFunction umat, const PlaneStrainUmatCall &c)
  {
    static constexpr double identity[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    const int    ndi = 3, nshr = 1, ntens = 4, layer = 1, kspt = 1;
    double       sse = 0, spd = 0, scd = 0, rpl = 0, ddsddt[4] = {}, drplde[4] = {}, drpldt = 0;
    const double temp = 0, dtemp = 0, predef = 0, dpred = 0, time[2] = {c.t_start, c.t_start};
    double       pnewdt = 1e30;
    int          kinc = c.kinc;
    umat(c.stress, c.statev, c.ddsdde, &sse, &spd, &scd, &rpl, ddsddt, drplde, &drpldt, c.stran, c.dstran, time,
         &c.dtime, &temp, &dtemp, &predef, &dpred, c.cmname, &ndi, &nshr, &ntens, &c.nstatv, c.props, &c.nprops,
         c.coords, identity, &pnewdt, &c.celent, identity, identity, &c.noel, &c.npt, &layer, &kspt, &c.kstep,
         &kinc, c.cmname_length);
    return pnewdt;
  }
} // namespace microplast::fe
