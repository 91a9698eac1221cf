/* microplast UMAT: Abaqus-compatible user material entry point and helpers.
 *
 * Library: libmicroplast_umat.so (C ABI, no C++ types cross it).
 * Conventions (Abaqus): tension positive; Voigt order 11, 22, 33, 12, 13, 23;
 * engineering shear strains (gamma = 2 eps); NTENS = 6 (NDI = 3, NSHR = 3) or
 * NTENS = 4 (plane strain / axisymmetric: NDI = 3, NSHR = 1, components
 * 11, 22, 33, 12; sigma_33 is returned, eps_33 is DSTRAN(3) as given, i.e.
 * 0 in plane strain). DDSDDE(i,j) = d(dSTRESS_i)/d(dSTRAN_j), column-major
 * (Fortran), the integrator's tangent (consistent for the implicit integrator;
 * a central difference of the update for the explicit ones, on elastic
 * increments too; explicit substepping replays the run's own substep
 * decisions where they stay accurate for the perturbed increments, else those
 * of a neighbouring update: the derivative of the update to its own
 * roughness, docs/umat.md "Tangent: accuracy and symmetry"; where no replay
 * holds, the message says so), non-symmetric in general. Units: SI (Pa).
 *
 * CMNAME selects the model (case-insensitive, trailing blanks ignored, any
 * suffix after '-', '_', '.' or ' ' ignored, a prefix ABAQUS with at most one
 * such separator after it stripped; the name must start at the first
 * character, a leading blank is an error):
 *   MICROSTRUCTURAL | MICRO, MODIFIED_CAM_CLAY | MCC,
 *   ORIGINAL_CAM_CLAY | OCC, LINEAR_ELASTIC | ELASTIC.
 * PROPS carries the parameters as reals (see docs/umat.md for the table):
 *   PROPS(1..P)  model parameters in the order of the model's parameter table;
 *   PROPS(P+1)   integrator: 0 implicit backward Euler, 1 explicit substepping,
 *                2 forward Euler;
 *   PROPS(P+2)   yield tolerance (<= 0: default 1e-10);
 *   PROPS(P+3)   substep tolerance STOL (<= 0: default 1e-4);
 *   PROPS(P+4)   max local iterations (<= 0: default 50);
 *   PROPS(P+5)   initial overconsolidation ratio p_x/p (<= 0: 1; else in [1, 1e6]);
 *   PROPS(P+6)   initial void ratio e0 (<= 0: the model's default; else in (0, 10]);
 *   PROPS(P+7)   optional: step error tolerance of the implicit integrator (<= 0: off;
 *                a converged increment whose local error estimate exceeds it keeps its
 *                result and lowers PNEWDT to 0.9 tol/estimate in [0.1, 0.9]).
 * NPROPS is P (tail defaults), P + 6 or P + 7.
 * STATEV: the model's state table (STATEV(1..S)), then three adapter slots:
 *   STATEV(S+1) 1 once initialised (0 on the first call: the state is then
 *               built from STRESS, PROPS(P+5) and PROPS(P+6); STRESS must then
 *               be finite with p > p_min, else a configuration error, except
 *               for LINEAR_ELASTIC),
 *   STATEV(S+2) status of the last call (0 converged, see docs/umat.md),
 *   STATEV(S+3) local iterations / substeps of the last call.
 * NSTATV must be >= S + 3 = microplast_umat_nstatv(model).
 * On any failure STRESS and STATEV(1..S) keep their start-of-increment
 * values, DDSDDE is the elastic stiffness (zero on a configuration error:
 * a model that cannot be built, NPROPS or NSTATV too small, PROPS out of
 * bounds, an initial STRESS with p <= p_min, a non-finite incoming STRESS or
 * STATEV, which is left as received) and PNEWDT is set below 1 (the model's
 * suggested step ratio; 0.25 on a configuration error). docs/umat.md has the
 * full table.
 */
#ifndef MICROPLAST_UMAT_H
#define MICROPLAST_UMAT_H

#ifdef __cplusplus
extern "C" {
#endif

#if defined(__GNUC__)
#define MICROPLAST_UMAT_API __attribute__((visibility("default")))
#else
#define MICROPLAST_UMAT_API
#endif

/* The Abaqus UMAT, as gfortran calls SUBROUTINE UMAT(...): every argument by
 * reference, plus the hidden length of CMNAME at the end (gfortran passes a
 * size_t, Intel Fortran an int; only its low 32 bits are read, which is
 * correct for both on little-endian 64-bit targets). */
MICROPLAST_UMAT_API void umat_(double* stress, double* statev, double* ddsdde, double* sse,
                               double* spd, double* scd, double* rpl, double* ddsddt,
                               double* drplde, double* drpldt, const double* stran,
                               const double* dstran, const double* time, const double* dtime,
                               const double* temp, const double* dtemp, const double* predef,
                               const double* dpred, const char* cmname, const int* ndi,
                               const int* nshr, const int* ntens, const int* nstatv,
                               const double* props, const int* nprops, const double* coords,
                               const double* drot, double* pnewdt, const double* celent,
                               const double* dfgrd0, const double* dfgrd1, const int* noel,
                               const int* npt, const int* layer, const int* kspt,
                               const int* kstep, int* kinc, int cmname_len);

/* Number of STATEV a host must reserve for `model` (model name or CMNAME
 * alias), or -1 for an unknown model. */
MICROPLAST_UMAT_API int microplast_umat_nstatv(const char* model);

/* Number of PROPS of the standard layout (parameters + 6 tail entries; a 7th, the
   optional step error tolerance, may be appended), or -1 for an unknown model. */
MICROPLAST_UMAT_API int microplast_umat_nprops(const char* model);

/* Fills props[0..*nprops) from a calibration or model file
 * (docs/parameter_files.md) for `model` ("" or NULL: the file's model;
 * "microstructural" for a calibration file). The tail carries the file's
 * integration options, OCR and e0. Returns 0 on success; otherwise non-zero
 * and a message naming the file, the field and the allowed range. */
MICROPLAST_UMAT_API int microplast_umat_props_from_file(const char* path, const char* model,
                                                        double* props, int max_props,
                                                        int* nprops, char* message,
                                                        int message_len);

/* Initial mean stress p0 [Pa, compression positive] of a file's
 * reference_state / initial_state; returns 0 on success, non-zero if the
 * file has none or cannot be read (message filled). */
MICROPLAST_UMAT_API int microplast_umat_initial_mean_stress(const char* path, double* p0,
                                                            char* message, int message_len);

/* Name of PROPS(index+1) (0-based index) or STATEV(index+1) of `model`,
 * written NUL-terminated into `name`; returns 0 on success, -1 if out of range. */
MICROPLAST_UMAT_API int microplast_umat_prop_name(const char* model, int index, char* name,
                                                  int name_len);
MICROPLAST_UMAT_API int microplast_umat_statev_name(const char* model, int index, char* name,
                                                    int name_len);

/* Message of the last umat_ call on the calling thread: cleared at the entry
 * of every call, so "" after a converged call; set by configuration errors
 * (also printed to stderr), integration failures and converged_unreliable
 * results. Returns its full length. */
MICROPLAST_UMAT_API int microplast_umat_last_error(char* message, int message_len);

#ifdef __cplusplus
}
#endif

#endif /* MICROPLAST_UMAT_H */
