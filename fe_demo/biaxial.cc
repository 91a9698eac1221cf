/* ---------------------------------------------------------------------
 * microplast-fe-biaxial: a plane-strain biaxial test in deal.II that reaches
 * its material only through an Abaqus-style UMAT shared library.
 *
 * @sect3{Introduction}
 *
 * A granular specimen (the DEM's 53 x 36 proportions) is first compressed
 * isotropically by tractions to a confining pressure p0 and then sheared by
 * moving its top platen down (axial displacement control) while the lateral
 * traction is either held at p0 (the simple "constant sigma_3" path) or
 * adjusted so that the in-plane mean stress p = (sigma_1 + sigma_3)/2 stays
 * at p0 (the path of the paper, Fig. 3).
 *
 * The program knows nothing of the constitutive model. It loads a shared
 * library with dlopen, looks up the Fortran-style symbol `umat_`, and calls
 * it at every quadrature point exactly as Abaqus/Standard would: plane
 * strain NTENS = 4 (11, 22, 33, 12), engineering shear, tension positive,
 * eps_33 = 0 with sigma_33 kept in the history, STATEV carried from one
 * converged increment to the next, DDSDDE used as the consistent tangent of
 * a global Newton method, and PNEWDT < 1 answered by cutting and retrying
 * the increment. Any UMAT with the Abaqus signature can be tested this way;
 * the project's own library `libmicroplast_umat.so` is the default.
 *
 * The program is written in the manner of a deal.II tutorial step and reads
 * from top to bottom: parameters, the UMAT interface, quadrature-point
 * history, the boundary-value problem (mesh, constraints, assembly, Newton
 * with a bordered system for the constant-p path, step cutting), adaptive
 * refinement with history transfer, output, and a small chart mode.
 * Results and discussion: fe_demo/doc/results.md and docs/fe_demo.md.
 * --------------------------------------------------------------------- */

#include <deal.II/base/conditional_ostream.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/base/quadrature_point_data.h>
#include <deal.II/base/geometry_info.h>
#include <deal.II/base/timer.h>
#include <deal.II/base/utilities.h>
#include <deal.II/distributed/grid_refinement.h>
#include <deal.II/distributed/solution_transfer.h>
#include <deal.II/distributed/tria.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q1.h>
#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/solver_gmres.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_solver.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_sparsity_pattern.h>
#include <deal.II/lac/trilinos_vector.h>
#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/error_estimator.h>
#include <deal.II/numerics/vector_tools.h>

#include <dlfcn.h>

#include <algorithm>
#include <cctype>
#include <array>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "calibration_manifest.hpp"
#include "umat_call.hpp"
#include "microplast/support/atomic_file.hpp"
#include "microplast/support/csv.hpp"
#include "microplast/support/error.hpp"
#include "microplast/support/format.hpp"
#include "microplast/support/plot.hpp"
#include "microplast/support/staging.hpp"

#ifndef MICROPLAST_FE_DEFAULT_UMAT
#define MICROPLAST_FE_DEFAULT_UMAT ""
#endif
#ifndef MICROPLAST_FE_SOURCE_DIR
#define MICROPLAST_FE_SOURCE_DIR "."
#endif

namespace microplast::fe
{
  using namespace dealii;
  namespace fs = std::filesystem;
  constexpr int dim = 2;

  // @sect3{Run-time parameters}
  //
  // Everything a user may want to change lives in a ParameterHandler file
  // (fe_demo/parameters.prm documents every entry). Patterns reject values of
  // the wrong kind while the file is read, and the checks in parse() reject
  // values that are of the right kind but physically meaningless; both name
  // the offending entry.
  struct Parameters
  {
    std::string file;
    // "Section/Entry" of every --set override: a message about such an entry names the command
    // line, where the value came from, not the .prm file (until session 34 it named the file).
    std::set<std::string> set_on_command_line;
    std::string source_of(const std::string &entry) const
    {
      return set_on_command_line.count(entry) ? std::string("command line") : file;
    }
    // Scene
    std::string scene, path, output_directory;
    // Geometry
    double width, height, imperfection_amplitude, imperfection_position,
      imperfection_size;
    unsigned int cells_x, cells_y, degree;
    // Loading
    double initial_pressure, confining_pressure, axial_strain, e0;
    double first_shear_increment; // floor on the first shear step's axial strain (0: uniform steps)
    unsigned int isotropic_steps, shear_steps, max_cuts;
    unsigned int growth_after;  // converged increments after a cut before the increment grows again (0: never)
    double       growth_factor; // growth per such run of increments, up to the nominal step
    double       min_increment; // floor of a cut increment, fraction of the nominal load step
    // Newton and linear solver
    unsigned int max_newton_iterations;
    double residual_tolerance;
    std::string linear_solver;
    double linear_tolerance;
    std::string tangent;        // umat | perturbation | automatic
    double perturbation_step;   // strain step of the perturbation tangent
    double perturbation_from;   // pseudo-time from which Tangent = perturbation applies
    unsigned int line_search_steps; // backtracking halvings per Newton iteration (0: none)
    unsigned int freeze_tangent_after; // Newton iteration from which each point keeps its tangent (0: never)
    // Refinement
    unsigned int refinement_cycles, refine_every, max_level;
    double refine_from_strain, refine_fraction;
    std::string refinement_indicator, refinement_strategy;
    // Material
    std::string umat_library, material_name, calibration_file, model;
    std::vector<double> properties;
    unsigned int n_state_variables;
    std::vector<double> initial_state;
    std::map<std::string, int> state_names;
    double ocr_at_p0;
    double step_error_tolerance;
    std::string work_invariants;
    // Output
    unsigned int vtu_every;
    bool write_png;
    // Debug: record every UMAT call of a few increment attempts (inputs and
    // outputs) and the Newton details of those attempts, for replay outside
    // the FE host (microplast-fe-umat-replay).
    std::string debug_call_log;
    double      debug_from_time;
    unsigned int debug_attempts;

    static void declare(ParameterHandler &prm);
    void        parse(ParameterHandler &prm);
  };

  void Parameters::declare(ParameterHandler &prm)
  {
    prm.enter_subsection("Scene");
    prm.declare_entry("Scene", "specimen", Patterns::Selection("element|specimen"),
                      "element: one cell, homogeneous (compare with microplast-point); "
                      "specimen: meshed specimen with an imperfection (shear band)");
    prm.declare_entry("Path", "constant p", Patterns::Selection("constant p|constant sigma3"),
                      "stress path of the shearing stage");
    prm.declare_entry("Output directory", "fe_results", Patterns::Anything(),
                      "where CSV, PNG and VTU files go (created if missing)");
    prm.leave_subsection();

    prm.enter_subsection("Geometry");
    prm.declare_entry("Width", "0.36", Patterns::Double(0), "specimen width (horizontal, x, direction 3) [m]");
    prm.declare_entry("Height", "0.53", Patterns::Double(0), "specimen height (vertical, y, axial direction 1) [m]");
    prm.declare_entry("Cells in x", "8", Patterns::Integer(1, 1000), "coarse cells across the width (specimen scene)");
    prm.declare_entry("Cells in y", "12", Patterns::Integer(1, 1000), "coarse cells along the height (specimen scene)");
    prm.declare_entry("Polynomial degree", "2", Patterns::Integer(1, 4), "degree of the Lagrange elements");
    prm.declare_entry("Imperfection amplitude", "0.02", Patterns::Double(0, 0.2),
                      "depth of a smooth indentation of the right side, relative to the width (0: none)");
    prm.declare_entry("Imperfection position", "0.5", Patterns::Double(0, 1),
                      "height of the indentation centre, relative to the height");
    prm.declare_entry("Imperfection size", "0.1", Patterns::Double(0, 1),
                      "half-length of the indentation (Gaussian width), relative to the height");
    prm.leave_subsection();

    prm.enter_subsection("Loading");
    prm.declare_entry("Initial pressure", "5e3", Patterns::Double(0),
                      "isotropic stress the specimen is built at (initial stress, tractions) [Pa]");
    prm.declare_entry("Confining pressure", "50e3", Patterns::Double(0),
                      "p0 reached by isotropic compression and kept during shearing [Pa]");
    prm.declare_entry("Isotropic steps", "10", Patterns::Integer(1, 100000), "load steps of stage 1");
    prm.declare_entry("Axial strain", "0.1", Patterns::Double(0, 0.5), "axial strain applied in stage 2");
    prm.declare_entry("Shear steps", "100", Patterns::Integer(1, 1000000), "load steps of stage 2");
    prm.declare_entry("First shear increment", "0", Patterns::Double(0, 0.5),
                      "floor on the axial strain of the first shear step (from the isotropic state, the tip "
                      "of the yield surface); when Axial strain / Shear steps is smaller, the first step takes "
                      "this much and the other Shear steps - 1 share the rest equally; 0: equal steps. With the "
                      "UMAT's step error control (Material/Step error tolerance or a PROPS(P+7) in Properties) "
                      "this much axial strain is also the one increment taken without the control (PROPS(P+7) "
                      "passed as 0), the rest of step 1 and every later step with it: from the tip the control "
                      "would cut below the floor (docs/fe_demo.md)");
    prm.declare_entry("Maximum step cuts", "10", Patterns::Integer(0, 30),
                      "an increment is halved (or cut as PNEWDT asks) at most this many times in a row");
    prm.declare_entry("Minimum increment", "1e-5", Patterns::Double(0, 1),
                      "smallest increment a cut may make, as a fraction of the nominal load step (as "
                      "Abaqus/Standard's minimum time increment, whose default is 1e-5 of a whole step, i.e. "
                      "of a stage here); a cut below it stops the run; 0: no floor (only Maximum step cuts "
                      "in a row)");
    prm.declare_entry("Step growth after", "2", Patterns::Integer(0, 1000),
                      "after a cut, the increment grows again by Step growth factor once this many increments "
                      "in a row have converged (Abaqus/Standard: 2), up to the nominal load step; 0: a cut "
                      "increment keeps its size to the end of the load step (sessions 1-5)");
    prm.declare_entry("Step growth factor", "1.5", Patterns::Double(1, 10),
                      "growth of the increment after Step growth after converged increments (Abaqus: 1.5)");
    prm.declare_entry("Initial void ratio", "0.2685", Patterns::Double(0, 10),
                      "e0 used to report e = e0 - (1 + e0) eps_v (small strain)");
    prm.leave_subsection();

    prm.enter_subsection("Newton");
    prm.declare_entry("Maximum iterations", "25", Patterns::Integer(1, 1000), "per increment");
    prm.declare_entry("Residual tolerance", "1e-10", Patterns::Double(0),
                      "on |R| / (p0 * width), R the out-of-balance force per unit thickness");
    prm.declare_entry("Linear solver", "direct", Patterns::Selection("direct|mumps|gmres-amg"),
                      "direct: Trilinos Amesos KLU (non-symmetric, exact; gathers the matrix on one rank); "
                      "mumps: Trilinos Amesos MUMPS (non-symmetric, exact, distributed over the ranks); "
                      "gmres-amg: GMRES with ML algebraic multigrid (large meshes)");
    prm.declare_entry("Linear tolerance", "1e-12", Patterns::Double(0),
                      "gmres-amg: GMRES stops when the true residual |b - K x| <= this * |b|");
    prm.declare_entry("Tangent", "umat", Patterns::Selection("umat|perturbation|automatic"),
                      "umat: the DDSDDE the UMAT returns; perturbation: the host differentiates the UMAT's "
                      "stress update itself, one extra call per in-plane strain component (forward "
                      "differences of DSTRAN by 'Perturbation step'), for UMATs whose DDSDDE is not the "
                      "derivative of their stress update (explicit substepping and forward Euler return the "
                      "continuum tangent at the end state: docs/accuracy/fe_meshed.md); about 4x the "
                      "assembly time; automatic: the UMAT's DDSDDE until an increment fails after at least "
                      "one Newton iteration (not a PNEWDT at the predictor, nor a PNEWDT < 1 from calls that "
                      "all kept their result: STATEV umat_status = 1, e.g. the step error control), then "
                      "perturbation for the rest of the load path (logged)");
    prm.declare_entry("Perturbation step", "1e-8", Patterns::Double(0),
                      "strain step of Tangent = perturbation (engineering shear strain for gamma_12)");
    prm.declare_entry("Perturbation from time", "0", Patterns::Double(0),
                      "Tangent = perturbation applies to increments starting at this pseudo-time or later "
                      "(stage 1: 0..1, shearing: 1..2; e.g. 1 = shearing only)");
    prm.declare_entry("Freeze tangent after", "0", Patterns::Integer(0, 1000),
                      "from this Newton iteration of an increment on, each point keeps the tangent it had at "
                      "that iteration (the residual stays exact, so the converged answer is unchanged): damps "
                      "the elastic/plastic flip-flop of points at a kink of their response (the tip of the "
                      "yield surface, docs/accuracy/fe_meshed.md); 0: the tangent of every iteration");
    prm.declare_entry("Line search steps", "0", Patterns::Integer(0, 20),
                      "backtracking line search: if a Newton update raises the residual norm (or an iterate "
                      "makes a UMAT call ask for PNEWDT < 1), the update is halved up to this many times "
                      "before it is taken; 0: full Newton steps, a PNEWDT < 1 at any iterate abandons the "
                      "increment (Abaqus's rule). An increment is only accepted at an iterate where every "
                      "UMAT call succeeded and the residual is below the tolerance");
    prm.leave_subsection();

    prm.enter_subsection("Refinement");
    prm.declare_entry("Cycles", "2", Patterns::Integer(0, 10), "adaptive refinements during shearing (0: none)");
    prm.declare_entry("From axial strain", "0.02", Patterns::Double(0),
                      "first refinement when the shearing strain passes this value");
    prm.declare_entry("Every", "15", Patterns::Integer(1), "shear steps between refinements");
    prm.declare_entry("Fraction", "0.25", Patterns::Double(0, 1), "fraction of cells refined (largest Kelly indicator)");
    prm.declare_entry("Maximum level", "3", Patterns::Integer(0, 12), "finest refinement level allowed");
    prm.declare_entry("Strategy", "during shearing", Patterns::Selection("during shearing|restart"),
                      "during shearing: refine at the given strains and carry the history over (nearest parent "
                      "point); restart: run the whole load path, refine where the indicator of the end state is "
                      "largest, and run it again from the start on the refined mesh (Cycles + 1 runs; no history "
                      "transfer, so no out-of-balance state inside a softening band)");
    prm.declare_entry("Indicator", "kelly", Patterns::Selection("kelly|plastic strain"),
                      "kelly: Kelly estimator of the displacement (model-independent); plastic strain: "
                      "cell average of the STATEV named eps_q_p (where the band forms)");
    prm.leave_subsection();

    prm.enter_subsection("Material");
    prm.declare_entry("UMAT library", MICROPLAST_FE_DEFAULT_UMAT, Patterns::Anything(),
                      "shared library exporting umat_ (Abaqus signature)");
    prm.declare_entry("Model", "microstructural", Patterns::Anything(),
                      "model name passed as CMNAME (and to the library's PROPS helper)");
    prm.declare_entry("Calibration file", "", Patterns::Anything(),
                      "calibration JSON from which the library's helper builds PROPS; empty: "
                      "calibration/data/default_calibration.json, else material/data/paper_calibration.json");
    prm.declare_entry("Properties", "", Patterns::List(Patterns::Double(), 0, 1000, ","),
                      "explicit PROPS (overrides the calibration file), comma separated");
    prm.declare_entry("State variables", "0", Patterns::Integer(0, 10000),
                      "NSTATV when Properties are given explicitly");
    prm.declare_entry("Initial state", "", Patterns::List(Patterns::Double(), 0, 10000, ","),
                      "initial STATEV when Properties are given explicitly (missing entries: 0)");
    prm.declare_entry("Overconsolidation ratio at p0", "0", Patterns::Double(0),
                      "p_x/p0 of the specimen once compressed to p0 (dense > 1, loose = 1); 0: the "
                      "calibration file's value. Sets the library's PROPS(P+5), the OCR at the initial "
                      "pressure, to this value times p0/(initial pressure): stage 1 is elastic as long as "
                      "p stays below p_x");
    prm.declare_entry("Step error tolerance", "0", Patterns::Double(0, 1),
                      "the library's optional PROPS(P+7) (implicit integrator only): a UMAT call whose local "
                      "error estimate exceeds it asks PNEWDT < 1, and the increment is cut as Maximum step "
                      "cuts allows (docs/umat.md, 'Accuracy and step size'); 0: off. Needs the calibration "
                      "file's PROPS (with explicit Properties, append it there). On a meshed specimen set "
                      "Loading/First shear increment too: that first increment from the tip is taken without "
                      "the control");
    prm.declare_entry("Plastic work invariants", "plane_2d", Patterns::Selection("plane_2d|3d"),
                      "invariants to which the STATEV eps_v_p and eps_q_p are conjugate (the model's): the "
                      "dissipated energy is accumulated as p d eps_v_p + q d eps_q_p (midpoint rule); "
                      "plane_2d: p = (s11+s22)/2, q = sqrt((s11-s22)^2 + 4 s12^2); 3d: p = tr s/3, q = sqrt(3 J2)");
    prm.declare_entry("State variable names", "", Patterns::Anything(),
                      "STATEV to average into the curve and show in VTU, as name:index (1-based, "
                      "Abaqus numbering), comma separated, e.g. 'N:1, eps_q_p:3'; adds to the names the "
                      "library's helper provides");
    prm.leave_subsection();

    prm.enter_subsection("Output");
    prm.declare_entry("VTU every", "10", Patterns::Integer(0), "write VTU every so many shear steps (0: last only)");
    prm.declare_entry("PNG", "true", Patterns::Bool(), "draw the band (cell map) and the curves as PNG");
    prm.leave_subsection();

    prm.enter_subsection("Debug");
    prm.declare_entry("UMAT call log", "", Patterns::Anything(),
                      "file name (in the output directory) of a CSV with every UMAT call of the first "
                      "'Attempts' increment attempts that start at t >= 'From time': Newton iteration, "
                      "cell, point, STRESS, STRAN, DSTRAN, STATEV in and out, DDSDDE, PNEWDT (PROPS and "
                      "CMNAME in its header); beside it <name>_newton.csv with the residual parts, the "
                      "Newton update and the largest DSTRAN per iteration. Replay the calls with "
                      "microplast-fe-umat-replay. Empty: off");
    prm.declare_entry("From time", "1", Patterns::Double(0),
                      "pseudo-time from which increments are recorded (stage 1: 0..1, shearing: 1..2)");
    prm.declare_entry("Attempts", "3", Patterns::Integer(1, 1000),
                      "increment attempts (accepted or abandoned) recorded from 'From time' on");
    prm.leave_subsection();
  }

  namespace
  {
  // The "Additional information" of a deal.II exception, on one line.
    std::string short_message(const std::exception &e)
    {
      std::string w = e.what();
      const auto a = w.find("Additional information:");
      if (a != std::string::npos)
        w = w.substr(a + 23);
      const auto st = w.find("Stacktrace:");
      if (st != std::string::npos)
        w = w.substr(0, st);
      std::string out;
      for (const char c : w)
        if (c == '\n' || c == '\t' || c == ' ')
          {
            if (!out.empty() && out.back() != ' ')
              out += ' ';
          }
        else if (c != '-' || !out.empty())
          out += c;
      while (!out.empty() && (out.back() == ' ' || out.back() == '-'))
        out.pop_back();
      return out;
    }

    std::vector<double> parse_doubles(const std::string &s)
    {
      std::vector<double> out;
      for (const auto &item : Utilities::split_string_list(s, ','))
        out.push_back(Utilities::string_to_double(item));
      return out;
    }
  } // namespace

  void Parameters::parse(ParameterHandler &prm)
  {
    prm.enter_subsection("Scene");
    scene            = prm.get("Scene");
    path             = prm.get("Path");
    output_directory = prm.get("Output directory");
    prm.leave_subsection();
    prm.enter_subsection("Geometry");
    width                  = prm.get_double("Width");
    height                 = prm.get_double("Height");
    cells_x                = prm.get_integer("Cells in x");
    cells_y                = prm.get_integer("Cells in y");
    degree                 = prm.get_integer("Polynomial degree");
    imperfection_amplitude = prm.get_double("Imperfection amplitude");
    imperfection_position  = prm.get_double("Imperfection position");
    imperfection_size      = prm.get_double("Imperfection size");
    prm.leave_subsection();
    prm.enter_subsection("Loading");
    initial_pressure   = prm.get_double("Initial pressure");
    confining_pressure = prm.get_double("Confining pressure");
    isotropic_steps    = prm.get_integer("Isotropic steps");
    axial_strain       = prm.get_double("Axial strain");
    shear_steps        = prm.get_integer("Shear steps");
    first_shear_increment = prm.get_double("First shear increment");
    max_cuts           = prm.get_integer("Maximum step cuts");
    min_increment      = prm.get_double("Minimum increment");
    growth_after       = prm.get_integer("Step growth after");
    growth_factor      = prm.get_double("Step growth factor");
    e0                 = prm.get_double("Initial void ratio");
    prm.leave_subsection();
    prm.enter_subsection("Newton");
    max_newton_iterations = prm.get_integer("Maximum iterations");
    residual_tolerance    = prm.get_double("Residual tolerance");
    linear_solver         = prm.get("Linear solver");
    linear_tolerance      = prm.get_double("Linear tolerance");
    tangent               = prm.get("Tangent");
    perturbation_step     = prm.get_double("Perturbation step");
    perturbation_from     = prm.get_double("Perturbation from time");
    line_search_steps     = prm.get_integer("Line search steps");
    freeze_tangent_after  = prm.get_integer("Freeze tangent after");
    prm.leave_subsection();
    prm.enter_subsection("Refinement");
    refinement_cycles  = prm.get_integer("Cycles");
    refine_from_strain = prm.get_double("From axial strain");
    refine_every       = prm.get_integer("Every");
    refine_fraction    = prm.get_double("Fraction");
    max_level          = prm.get_integer("Maximum level");
    refinement_indicator = prm.get("Indicator");
    refinement_strategy  = prm.get("Strategy");
    prm.leave_subsection();
    prm.enter_subsection("Material");
    umat_library      = prm.get("UMAT library");
    model             = prm.get("Model");
    calibration_file  = prm.get("Calibration file");
    properties        = parse_doubles(prm.get("Properties"));
    n_state_variables = prm.get_integer("State variables");
    initial_state     = parse_doubles(prm.get("Initial state"));
    ocr_at_p0         = prm.get_double("Overconsolidation ratio at p0");
    step_error_tolerance = prm.get_double("Step error tolerance");
    work_invariants   = prm.get("Plastic work invariants");
    for (const auto &item : Utilities::split_string_list(prm.get("State variable names"), ','))
      {
        const auto colon = item.find(':');
        int index = 0;
        try
          {
            index = colon == std::string::npos ? 0 : Utilities::string_to_int(item.substr(colon + 1));
          }
        catch (...)
          {
            index = 0;
          }
        if (colon == std::string::npos || index < 1)
          throw InputError(source_of("Material/State variable names"), "Material/State variable names",
                           "entry '" + item + "' is not name:index with a 1-based index");
        state_names[Utilities::trim(item.substr(0, colon))] = index - 1;
      }
    prm.leave_subsection();
    prm.enter_subsection("Output");
    vtu_every = prm.get_integer("VTU every");
    write_png = prm.get_bool("PNG");
    prm.leave_subsection();
    prm.enter_subsection("Debug");
    debug_call_log  = prm.get("UMAT call log");
    debug_from_time = prm.get_double("From time");
    debug_attempts  = prm.get_integer("Attempts");
    prm.leave_subsection();

    // Checks the patterns cannot express. Each names its entry, and where its value came from; a
    // check that compares two entries also says so of the other one when --set gave it (until
    // session 35 only the checked entry's source was named, so a confining pressure from the file
    // was reported against an initial pressure the file did not hold).
    auto require = [this](bool ok, const std::string &entry, const std::string &what,
                          std::initializer_list<const char *> other_entries = {}) {
      if (ok)
        return;
      std::string also;
      int n_also = 0;
      for (const char *other : other_entries)
        if (set_on_command_line.count(other))
          also += std::string(n_also++ == 0 ? "; " : " and ") + other;
      if (n_also > 0)
        also += std::string(n_also == 1 ? " was" : " were") + " set on the command line";
      throw InputError(source_of(entry), entry, what + also);
    };
    require(width > 0, "Geometry/Width", "must be > 0 m");
    require(height > 0, "Geometry/Height", "must be > 0 m");
    require(initial_pressure > 0, "Loading/Initial pressure", "must be > 0 Pa (granular soil has no tensile strength)");
    require(confining_pressure >= initial_pressure, "Loading/Confining pressure",
            "must be >= Loading/Initial pressure (" + format_exact(initial_pressure) + " Pa)",
            {"Loading/Initial pressure"});
    require(axial_strain > 0, "Loading/Axial strain", "must be in (0, 0.5]");
    require(first_shear_increment < axial_strain || first_shear_increment <= axial_strain / shear_steps,
            "Loading/First shear increment", "must be smaller than Loading/Axial strain",
            {"Loading/Axial strain", "Loading/Shear steps"});
    require(residual_tolerance > 0 && residual_tolerance < 1e-2, "Newton/Residual tolerance", "must be in (0, 1e-2)");
    require(linear_tolerance > 0 && linear_tolerance < 1e-2, "Newton/Linear tolerance", "must be in (0, 1e-2)");
    require(perturbation_step > 0 && perturbation_step <= 1e-4, "Newton/Perturbation step", "must be in (0, 1e-4]");
    require(refine_fraction > 0 || refinement_cycles == 0, "Refinement/Fraction", "must be > 0 when Refinement/Cycles > 0",
            {"Refinement/Cycles"});
    require(imperfection_size > 0 || imperfection_amplitude == 0, "Geometry/Imperfection size",
            "must be > 0 when there is an imperfection", {"Geometry/Imperfection amplitude"});
    require(!umat_library.empty(), "Material/UMAT library",
            "is empty: no default library was built with this program; give the path of a shared "
            "library exporting umat_");
    require(n_state_variables >= initial_state.size(), "Material/Initial state",
            "has more values than Material/State variables", {"Material/State variables"});
    // Where the outputs go, checked before the run rather than at its end: until session 40 an
    // output directory that was a file (or under one) let the whole run go and then ended with the
    // library's "filesystem error: cannot create directories", exit 1, nothing written; an empty one
    // wrote into the working directory; a call log with an absolute path or '..' was written outside
    // the output directory its documentation names.
    const std::string output_problem = output_folder_problem(output_directory);
    require(output_problem.empty(), "Scene/Output directory", output_problem);
    if (!debug_call_log.empty())
      {
        const fs::path log(debug_call_log);
        const bool inside = log.is_relative() && log.has_filename() && log.filename() != "." &&
                            std::none_of(log.begin(), log.end(), [](const fs::path &c) { return c == ".."; });
        require(inside, "Debug/UMAT call log",
                "'" + debug_call_log + "' must be a file name inside Scene/Output directory (relative, no '..')");
        const std::string log_problem = output_folder_problem((fs::path(output_directory) / log.parent_path()).string());
        require(log_problem.empty(), "Debug/UMAT call log", log_problem);
      }
    if (scene == "element")
      cells_x = cells_y = 1;
  }

  // @sect3{The Abaqus UMAT as an outside code sees it}
  //
  // The signature is Abaqus/Standard's, called from C (umat_call.hpp: UmatFunction, and
  // call_plane_strain(), the one place where the plane-strain embedding NDI 3, NSHR 1,
  // NTENS 4 is written).

  // What Abaqus would read from the *USER MATERIAL and *DEPVAR cards: the
  // name, PROPS, NSTATV and the initial STATEV (Abaqus: SDVINI), plus the
  // names of a few state variables the output should show.
  struct MaterialCard
  {
    std::string                   name;
    std::vector<double>           props;
    std::vector<double>           initial_state;
    std::map<std::string, int>    state_index; // e.g. "N" -> 0
    std::string                   source;      // where PROPS came from (for the log)
    // 0-based index of the library's optional PROPS(P+7), the step error control (umat.h), when
    // fe_demo can tell that the list has it (it appended it, or NPROPS = microplast_umat_nprops + 1);
    // -1 otherwise. props_held: the same PROPS with that entry 0 (the control off).
    int                           step_error_entry = -1;
    std::vector<double>           props_held;
    bool step_error_control() const { return step_error_entry >= 0 && props[step_error_entry] > 0; }
    // A call of this material: CMNAME, PROPS, NSTATV filled in, the rest the defaults of PlaneStrainUmatCall.
    PlaneStrainUmatCall call() const
    {
      PlaneStrainUmatCall c;
      c.props         = props.data();
      c.nprops        = static_cast<int>(props.size());
      c.nstatv        = static_cast<int>(initial_state.size());
      c.cmname        = name.c_str();
      c.cmname_length = name.size();
      return c;
    }
    void set_step_error_entry(int index)
    {
      step_error_entry               = index;
      props_held                     = props;
      props_held[std::size_t(index)] = 0.0;
    }
  };

  class UmatLibrary
  {
  public:
    UmatLibrary(const std::string &path, const std::string &source)
    {
      handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (handle == nullptr)
        throw InputError(source, "Material/UMAT library", std::string("cannot be loaded: ") + dlerror());
      umat = reinterpret_cast<UmatFunction>(dlsym(handle, "umat_"));
      // Optional: the project's library explains a PNEWDT < 1 through this.
      last_error = reinterpret_cast<int (*)(char *, int)>(dlsym(handle, "microplast_umat_last_error"));
      if (umat == nullptr)
        throw InputError(source, "Material/UMAT library", path + " does not export the symbol umat_");
    }
    ~UmatLibrary()
    {
      if (handle != nullptr)
        dlclose(handle);
    }
    UmatLibrary(const UmatLibrary &) = delete;
    UmatLibrary &operator=(const UmatLibrary &) = delete;

    void *symbol(const char *name) const { return dlsym(handle, name); }

    std::string last_error_message() const
    {
      if (last_error == nullptr)
        return "";
      char buffer[512] = {0};
      last_error(buffer, int(sizeof buffer));
      return buffer;
    }

    UmatFunction umat = nullptr;
    int (*last_error)(char *, int) = nullptr;

  private:
    void *handle = nullptr;
  };

  // PROPS come either from the parameter file, or from the calibration file
  // through the library's own C helper (the way a user would fill the
  // *USER MATERIAL card with the library's tool). See make_material_card().
  MaterialCard make_material_card(const Parameters &par, const UmatLibrary &lib);

  // @sect3{Quadrature-point history}
  //
  // Each quadrature point keeps what a UMAT needs at the start of an
  // increment (stress including sigma_33, total strain, STATEV) and what the
  // current Newton iterate produced. Only the converged part matters when
  // the mesh is refined (see refine_mesh()).
  struct PointHistory
  {
    std::array<double, 4> stress{}, strain{}; // start of increment, Abaqus order
    std::vector<double>   statev;
    std::array<double, 4> trial_stress{}, trial_strain{};
    std::vector<double>   trial_statev;
    std::array<double, 9> tangent{}; // 3x3 in-plane block (11, 22, 12) of DDSDDE
    double                JxW = 0;   // quadrature weight times Jacobian (for the dissipated energy)
  };

  // @sect3{The BiaxialTest class}
  class BiaxialTest
  {
  public:
    explicit BiaxialTest(const Parameters &par);
    void run();

  private:
    using Cell = typename DoFHandler<dim>::active_cell_iterator;
    enum class Stage { isotropic = 1, shearing = 2 };

    void make_grid();
    void setup_system();
    void initialize_history(bool all_cells);
    void check_umat_accepts_initial_state() const;
    struct AssemblyResult
    {
      double pnewdt = 1e30, top_force = 0;
      std::string pnewdt_where;
      // largest |DSTRAN| component over the points, points with PNEWDT < 1
      double max_dstran = 0;
      unsigned int points_cut = 0;
      // every call that asked PNEWDT < 1 kept a usable result (the project's STATEV umat_status = 1:
      // a step size request, e.g. the step error control), rather than failing
      bool step_size_requests_only = true;
    };
    AssemblyResult assemble(const double time, const double dtime, const int kinc);
    /// "" or why the linear solve failed (on any rank): the caller cuts the increment
    std::string    solve_linear(TrilinosWrappers::MPI::Vector &x, const TrilinosWrappers::MPI::Vector &b,
                                bool factorize);
    void           solve_linear_system(TrilinosWrappers::MPI::Vector &x, const TrilinosWrappers::MPI::Vector &b,
                                       bool factorize);
    struct IncrementResult
    {
      bool         converged = false;
      double       pnewdt    = 1e30;
      std::string  reason;
      unsigned int iterations = 0; // Newton iterations (solves) done before it ended
      bool         step_size_request = false; // abandoned on PNEWDT < 1 from calls that all kept a usable result
    };
    IncrementResult solve_increment(double t_new, double dt, double target_top, double target_lateral,
                                    double delta_top_displacement, int kinc);
    // nominal_span > 0: the pseudo-time span that Loading/Minimum increment refers to, when a load
    // step is advanced in pieces (the held first shear increment); 0: t_new - time
    bool            advance(double t_new, double top_traction, double lateral_traction,
                            double top_displacement_increment, unsigned int step, double nominal_span = 0);
    void            accept_increment();
    void            restore_increment();
    void            refine_mesh();
    void            transfer_and_setup_after_refinement();
    Vector<float>   refinement_indicator_of_state() const;
    void            refine_for_restart();
    bool            run_load_path();
    void            record_row(unsigned int step);
    void            write_vtu(unsigned int step);
    void            remove_stale_vtu();
    // The VTU of the end of the run carries this step number.
    static constexpr unsigned int final_vtu_step = 9999999;
    // VTU outputs refused because a field was not finite (the run then ends with an error).
    unsigned int    vtu_refused = 0;
    std::string     first_vtu_refusal;
    void            write_band_map();
    void            write_outputs();
    double          boundary_mean_displacement(types::boundary_id id, unsigned int component) const;

    const Parameters &par;
    MPI_Comm          comm;
    ConditionalOStream pcout;
    UmatLibrary        library;
    MaterialCard       card;

    parallel::distributed::Triangulation<dim> triangulation;
    FESystem<dim>                             fe;
    DoFHandler<dim>                           dof_handler;
    const QGauss<dim>                         quadrature;
    const QGauss<dim - 1>                     face_quadrature;
    CellDataStorage<typename Triangulation<dim>::cell_iterator, PointHistory> history;

    IndexSet                       owned_dofs, relevant_dofs;
    AffineConstraints<double>      hanging_constraints, newton_constraints;
    TrilinosWrappers::SparseMatrix tangent_matrix;
    TrilinosWrappers::MPI::Vector  solution, solution_old, solution_previous_step; // ghosted
    TrilinosWrappers::MPI::Vector  residual, top_indicator_owned, lateral_load, top_load,
      top_force_gradient;
    TrilinosWrappers::MPI::Vector  top_indicator; // ghosted
    std::map<types::global_dof_index, double> top_dofs;
    std::vector<std::pair<types::global_dof_index, double>> owned_y_dofs; // (dof, y of its support point)
    std::unique_ptr<TrilinosWrappers::SolverDirect> direct_solver;
    std::unique_ptr<SolverControl>                  direct_control;
    // A member, not a function-local static: a static ML preconditioner outlived MPI_Finalize,
    // and its destructor's MPI_Comm_free aborted every gmres-amg run at exit, exit code 1 after
    // a complete run (until session 40; no test ran that solver).
    std::unique_ptr<TrilinosWrappers::PreconditionAMG> amg_preconditioner;

    // The load state: stage, pseudo-time, the top traction (stage 1), the
    // lateral traction (compression positive), previous increments for the
    // predictor.
    Stage  stage = Stage::isotropic;
    double time = 0, top_traction = 0, lateral_traction = 0, lateral_traction_old = 0,
           lateral_traction_previous = 0;
    double shear_start_strain = 0;
    bool   have_previous_increment = false;
    double previous_dt = 0;
    unsigned int refinements_done = 0, total_cuts = 0, total_newton = 0, kinc_counter = 0, step_growths = 0;

    CsvTable curve, newton_log, timing, curve_template, newton_template, timing_template;
    CsvTable passes; // restart strategy: one row per pass
    double   assembly_seconds = 0, solver_seconds = 0;
    unsigned int step_newton = 0, step_cuts = 0;

    // Debug recording (Debug/UMAT call log): on while an attempt is recorded.
    CsvTable     debug_calls, debug_newton;
    bool         debug_recording = false;
    unsigned int debug_attempts_done = 0, debug_iteration = 0;
    void         write_debug_logs() const;
    unsigned long regularized_points = 0, total_regularized = 0;
    unsigned long perturbation_fallbacks = 0; // Tangent = perturbation: points left with the UMAT's DDSDDE
    bool          perturbation_active    = false; // the perturbation tangent is in use (automatic: after a failure)
    bool          step_error_held        = false; // the first shear increment: PROPS(P+7) passed as 0 (run())
    int           umat_status_index      = -1;    // the project's STATEV umat_status (0-based), -1: none
    unsigned long line_search_backtracks = 0;     // halvings of Newton updates (Newton/Line search steps)

    // Energies per unit thickness [J/m]: the work of the boundary tractions
    // (from the measured curve) and the plastic dissipation, accumulated at
    // every accepted increment from the STATEV eps_v_p and eps_q_p, which the
    // model reports as the plastic strains conjugate to its p and q.
    bool   track_plastic_work = false;
    int    eps_v_p_index = -1, eps_q_p_index = -1;
    double plastic_work = 0, external_work = 0;
    double plastic_work_of(const PointHistory &h) const;
    void   write_summary();
    struct BandMeasure
    {
      bool         measured = false;
      std::size_t  n_cells = 0, cells_in_band = 0;
      double       max_value = 0, inclination_deg = 0, width = 0, width_cells = 0, length = 0, cell_edge = 0,
             radius_ratio = 0, centre_x = 0, centre_y = 0;
    } band;
  };

  BiaxialTest::BiaxialTest(const Parameters &par_)
    : par(par_)
    , comm(MPI_COMM_WORLD)
    , pcout(std::cout, Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0)
    , library(par.umat_library, par.source_of("Material/UMAT library"))
    , card(make_material_card(par, library))
    , triangulation(comm, Triangulation<dim>::none,
                    parallel::distributed::Triangulation<dim>::no_automatic_repartitioning)
    , fe(FE_Q<dim>(par.degree), dim)
    , dof_handler(triangulation)
    , quadrature(par.degree + 1)
    , face_quadrature(par.degree + 1)
  {
    std::vector<std::string> columns = {"t", "eps_1", "eps_3", "eps_v", "sigma_1", "sigma_3", "p",
                                        "q", "stress_ratio", "e", "sigma_2", "external_work"};
    {
      const auto v = card.state_index.find("eps_v_p"), q = card.state_index.find("eps_q_p");
      if (v != card.state_index.end() && q != card.state_index.end())
        {
          track_plastic_work = true;
          eps_v_p_index      = v->second;
          eps_q_p_index      = q->second;
          columns.push_back("plastic_work");
        }
    }
    for (const auto &[name, index] : card.state_index)
      columns.push_back(name);
    if (const auto status = card.state_index.find("umat_status"); status != card.state_index.end())
      umat_status_index = status->second;
    if (par.refinement_indicator == "plastic strain" && card.state_index.count("eps_q_p") == 0)
      throw InputError(par.source_of("Refinement/Indicator"), "Refinement/Indicator",
                       "'plastic strain' needs a state variable named eps_q_p (Material/State variable names)");
    for (const char *c : {"stage", "newton_iterations", "step_cuts", "n_dofs"})
      columns.push_back(c);
    curve      = CsvTable(columns);
    newton_log = CsvTable({"step", "t", "stage", "iteration", "residual", "converged"});
    timing     = CsvTable({"step", "t", "stage", "ranks", "n_dofs", "step_seconds", "newton_iterations",
                           "seconds_per_iteration", "assembly_seconds", "solver_seconds"});
    passes = CsvTable({"pass", "cells", "dofs", "shear_steps_done", "newton_iterations", "step_cuts", "seconds"});
    if (!par.debug_call_log.empty())
      {
        std::vector<std::string> c = {"attempt", "kinc", "t", "dtime", "iteration", "noel", "npt", "x", "y"};
        const std::size_t nstatv = card.initial_state.size();
        for (const char *group : {"stress_in", "stran", "dstran"})
          for (int i = 1; i <= 4; ++i)
            c.push_back(std::string(group) + "_" + std::to_string(i));
        for (std::size_t i = 1; i <= nstatv; ++i)
          c.push_back("statev_in_" + std::to_string(i));
        for (int i = 1; i <= 4; ++i)
          c.push_back("stress_out_" + std::to_string(i));
        for (std::size_t i = 1; i <= nstatv; ++i)
          c.push_back("statev_out_" + std::to_string(i));
        for (int j = 1; j <= 4; ++j)
          for (int i = 1; i <= 4; ++i)
            c.push_back("ddsdde_" + std::to_string(i) + std::to_string(j)); // DDSDDE(i, j)
        c.push_back("pnewdt");
        c.push_back("props_held"); // 1: the call got the props_held PROPS (the held first shear increment)
        debug_calls  = CsvTable(c);
        debug_newton = CsvTable({"attempt", "kinc", "t", "dt", "iteration", "residual", "residual_force",
                                 "constraint", "max_dstran", "points_cut", "du_max", "d_lateral_traction",
                                 "lateral_traction"});
        auto listed = [](const std::vector<double> &values) {
          std::ostringstream out;
          out << std::setprecision(17);
          for (std::size_t i = 0; i < values.size(); ++i)
            out << (i ? ", " : "") << values[i];
          return out.str();
        };
        for (CsvTable *t : {&debug_calls, &debug_newton})
          {
            t->set_comment("cmname", card.name);
            t->set_comment("props", listed(card.props));
            if (!card.props_held.empty())
              {
                t->set_comment("props_held", listed(card.props_held));
                t->set_comment("props_held_calls", "the calls with props_held = 1 got these PROPS (PROPS(" +
                                                     std::to_string(card.step_error_entry + 1) +
                                                     ") = 0: the held first shear increment)");
              }
            t->set_comment("nstatv", std::to_string(nstatv));
            t->set_comment("ntens", "4 (plane strain: 11, 22, 33, 12; gamma_12 engineering shear strain)");
            t->set_comment("residual", "|R|/(p0 W) with R the out-of-balance force; constraint: c/p0 of the "
                                       "constant-p row; residual = sqrt(residual_force^2 + constraint^2)");
          }
      }
    for (CsvTable *t : {&curve, &newton_log, &timing, &passes, &debug_calls, &debug_newton})
      {
        t->set_comment("program", std::string("microplast-fe-biaxial ") + version_string());
        t->set_comment("parameters", par.file);
        t->set_comment("scene", par.scene + ", path " + par.path);
        t->set_comment("umat", par.umat_library + " (CMNAME " + card.name + ")");
        t->set_comment("props_source", card.source);
        t->set_comment("signs", "compression positive, SI units (Pa)");
      }
  }

  // @sect3{Mesh and the imperfection}
  //
  // A rectangle with boundary ids left 0, right 1, bottom 2, top 3. The
  // imperfection of the specimen scene is geometric and so independent of
  // the model behind the UMAT: the right side is indented by a smooth
  // Gaussian bump, the interior follows linearly in x.
  void BiaxialTest::make_grid()
  {
    GridGenerator::subdivided_hyper_rectangle(triangulation, {par.cells_x, par.cells_y}, Point<dim>(0, 0),
                                              Point<dim>(par.width, par.height), true);
    if (par.scene == "specimen" && par.imperfection_amplitude > 0)
      GridTools::transform(
        [this](const Point<dim> &x) {
          const double yc = par.imperfection_position * par.height, w = par.imperfection_size * par.height;
          const double bump = std::exp(-std::pow((x[1] - yc) / w, 2));
          return Point<dim>(x[0] - par.imperfection_amplitude * par.width * (x[0] / par.width) * bump, x[1]);
        },
        triangulation);
  }

  // @sect3{Degrees of freedom and constraints}
  //
  // Two constraint sets: the hanging-node constraints alone (applied to the
  // solution after refinement), and those plus the homogeneous Dirichlet
  // conditions that the Newton updates obey. Bottom: u_y = 0; the bottom-left
  // corner: u_x = 0 (smooth platens, no rigid-body motion); stage 2 adds the
  // top u_y, whose values are set in the solution vector directly.
  void BiaxialTest::setup_system()
  {
    dof_handler.distribute_dofs(fe);
    owned_dofs = dof_handler.locally_owned_dofs();
    DoFTools::extract_locally_relevant_dofs(dof_handler, relevant_dofs);

    hanging_constraints.clear();
    hanging_constraints.reinit(relevant_dofs);
    DoFTools::make_hanging_node_constraints(dof_handler, hanging_constraints);
    hanging_constraints.close();

    const FEValuesExtractors::Scalar ux(0), uy(1);
    newton_constraints.clear();
    newton_constraints.reinit(relevant_dofs);
    newton_constraints.merge(hanging_constraints);
    DoFTools::make_zero_boundary_constraints(dof_handler, 2, newton_constraints, fe.component_mask(uy));
    if (stage == Stage::shearing)
      DoFTools::make_zero_boundary_constraints(dof_handler, 3, newton_constraints, fe.component_mask(uy));
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (!cell->is_artificial())
        for (const unsigned int v : cell->vertex_indices())
          if (cell->vertex(v).norm() < 1e-12 * par.width)
            {
              const auto dof = cell->vertex_dof_index(v, 0);
              if (newton_constraints.can_store_line(dof) && !newton_constraints.is_constrained(dof))
                newton_constraints.add_line(dof);
            }
    newton_constraints.close();

    TrilinosWrappers::SparsityPattern sparsity(owned_dofs, owned_dofs, relevant_dofs, comm);
    DoFTools::make_sparsity_pattern(dof_handler, sparsity, newton_constraints, false,
                                    Utilities::MPI::this_mpi_process(comm));
    sparsity.compress();
    tangent_matrix.reinit(sparsity);

    solution.reinit(owned_dofs, relevant_dofs, comm);
    solution_old.reinit(owned_dofs, relevant_dofs, comm);
    solution_previous_step.reinit(owned_dofs, relevant_dofs, comm);
    for (auto *v : {&residual, &top_indicator_owned, &lateral_load, &top_load, &top_force_gradient})
      v->reinit(owned_dofs, comm);
    top_indicator.reinit(owned_dofs, relevant_dofs, comm);

    // The top indicator v is 1 at every top u_y dof (including hanging ones,
    // so v is conforming): the top force is v . F_int, by virtual work.
    top_dofs.clear();
    VectorTools::interpolate_boundary_values(dof_handler, 3, Functions::ConstantFunction<dim>(1.0, dim),
                                             top_dofs, fe.component_mask(uy));
    for (const auto &[dof, value] : top_dofs)
      if (owned_dofs.is_element(dof))
        top_indicator_owned[dof] = value;
    top_indicator_owned.compress(VectorOperation::insert);
    top_indicator = top_indicator_owned;

    // Heights of the u_y support points, for the affine predictor.
    owned_y_dofs.clear();
    {
      std::map<types::global_dof_index, Point<dim>> support;
      DoFTools::map_dofs_to_support_points(MappingQ1<dim>(), dof_handler, support);
      std::vector<types::global_dof_index> cell_dofs(fe.n_dofs_per_cell());
      std::vector<bool> seen(dof_handler.n_locally_owned_dofs(), false);
      for (const auto &cell : dof_handler.active_cell_iterators())
        if (cell->is_locally_owned())
          {
            cell->get_dof_indices(cell_dofs);
            for (unsigned int i = 0; i < fe.n_dofs_per_cell(); ++i)
              if (fe.system_to_component_index(i).first == 1 && owned_dofs.is_element(cell_dofs[i]))
                {
                  const auto local = owned_dofs.index_within_set(cell_dofs[i]);
                  if (!seen[local])
                    {
                      seen[local] = true;
                      owned_y_dofs.emplace_back(cell_dofs[i], support.at(cell_dofs[i])[1]);
                    }
                }
          }
    }

    // Load vectors of a unit compressive traction on the sides (b) and on the
    // top (a), condensed like the residual.
    FEFaceValues<dim> fe_face(fe, face_quadrature, update_values | update_normal_vectors | update_JxW_values);
    std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
    Vector<double> b_cell(fe.n_dofs_per_cell()), a_cell(fe.n_dofs_per_cell());
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          b_cell = 0;
          a_cell = 0;
          for (const auto &face : cell->face_iterators())
            if (face->at_boundary() && (face->boundary_id() == 0 || face->boundary_id() == 1 ||
                                        face->boundary_id() == 3))
              {
                fe_face.reinit(cell, face);
                Vector<double> &target = face->boundary_id() == 3 ? a_cell : b_cell;
                for (unsigned int q = 0; q < face_quadrature.size(); ++q)
                  for (unsigned int i = 0; i < fe.n_dofs_per_cell(); ++i)
                    {
                      const unsigned int c = fe.system_to_component_index(i).first;
                      target(i) += -fe_face.normal_vector(q)[c] * fe_face.shape_value(i, q) * fe_face.JxW(q);
                    }
              }
          cell->get_dof_indices(dofs);
          newton_constraints.distribute_local_to_global(b_cell, dofs, lateral_load);
          newton_constraints.distribute_local_to_global(a_cell, dofs, top_load);
        }
    lateral_load.compress(VectorOperation::add);
    top_load.compress(VectorOperation::add);
    direct_solver.reset();
    amg_preconditioner.reset();
  }

  void BiaxialTest::initialize_history(const bool all_cells)
  {
    for (const auto &cell : triangulation.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          if (!all_cells && history.try_get_data(cell))
            continue;
          history.initialize(cell, quadrature.size());
          for (auto &h : history.get_data(cell))
            {
              // The specimen is built at an isotropic stress (tension
              // positive, sigma_33 included: plane strain from a geostatic
              // state) with the material's initial state variables.
              h->stress = {-par.initial_pressure, -par.initial_pressure, -par.initial_pressure, 0};
              h->strain = {0, 0, 0, 0};
              h->statev = card.initial_state;
              h->trial_stress = h->stress;
              h->trial_strain = h->strain;
              h->trial_statev = h->statev;
            }
        }
  }

  // @sect3{The UMAT at the initial state}
  //
  // A UMAT that asks PNEWDT < 1 for a zero strain increment at the initial
  // stress and STATEV refuses the material's configuration, which no cut of
  // the increment can mend: it is an input error before the run (exit 2) with
  // the UMAT's own message, and nothing is written. Until session 39 the run
  // cut its first increment Loading/Maximum step cuts times and stopped with
  // exit 1 (found by docs/fe_studies/prm_fuzz_s39: a one-number
  // Material/Properties, an initial OCR above the UMAT's bound, an initial
  // pressure below the model's p_min). Every rank makes the same call at the
  // same (homogeneous) state, so every rank refuses.
  void BiaxialTest::check_umat_accepts_initial_state() const
  {
    std::array<double, 4> stress = {-par.initial_pressure, -par.initial_pressure, -par.initial_pressure, 0};
    const std::array<double, 4> strain{}, dstran{};
    std::vector<double> statev = card.initial_state;
    statev.resize(std::max<std::size_t>(statev.size(), 1)); // (a pointer to read even when NSTATV = 0)
    double ddsdde[16] = {};
    PlaneStrainUmatCall call = card.call();
    call.stress = stress.data();
    call.statev = statev.data();
    call.ddsdde = ddsdde;
    call.stran  = strain.data();
    call.dstran = dstran.data();
    call.celent = par.width;
    const double pnewdt = call_plane_strain(library.umat, call);
    if (pnewdt < 1)
      {
        const std::string why = library.last_error_message();
        throw InputError(par.file, "Material",
                         "the UMAT (PROPS from " + card.source +
                           ") refuses the initial state (a zero strain increment at Loading/Initial pressure = " +
                           format_g(par.initial_pressure) + " Pa with the initial STATEV returned PNEWDT = " +
                           format_g(pnewdt) + ")" + (why.empty() ? std::string() : ": " + why));
      }
  }

  // @sect3{Assembly: one UMAT call per quadrature point}
  //
  // For the current iterate u the strain at each point is eps(u); the UMAT
  // receives the converged state of the start of the increment and
  // DSTRAN = eps(u) - STRAN, exactly as in Abaqus, and returns the stress,
  // STATEV and DDSDDE at the end of the increment. From these follow the
  // residual R = F_ext - F_int and the tangent K = dF_int/du, both condensed.
  // Also assembled: g = K^T v, the derivative of the top force v . F_int, which
  // the constant-p path needs (see solve_increment()).
  BiaxialTest::AssemblyResult BiaxialTest::assemble(const double t, const double dtime, const int kinc)
  {
    const auto start = std::chrono::steady_clock::now();
    AssemblyResult result;
    tangent_matrix = 0;
    residual       = 0;
    top_force_gradient = 0;

    FEValues<dim> fe_values(fe, quadrature, update_gradients | update_quadrature_points | update_JxW_values);
    const unsigned int n_dofs = fe.n_dofs_per_cell(), n_q = quadrature.size();
    FullMatrix<double> cell_matrix(n_dofs, n_dofs);
    Vector<double> cell_rhs(n_dofs), cell_g(n_dofs), cell_v(n_dofs);
    std::vector<types::global_dof_index> dofs(n_dofs);
    std::vector<SymmetricTensor<2, dim>> strains(n_q);
    const FEValuesExtractors::Vector displacement(0);

    PlaneStrainUmatCall call = card.call();
    call.kstep   = static_cast<int>(stage);
    call.t_start = t - dtime;
    call.dtime   = dtime;
    call.kinc    = kinc;
    // (Loading/First shear increment with the step error control: that increment's calls get the
    // control's entry as 0, the rest of the load path the card's PROPS)
    if (step_error_held)
      call.props = card.props_held.data();
    double ddsdde[16];
    static const unsigned int in_plane[3] = {0, 1, 3};
    double top_force = 0;

    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fe_values.reinit(cell);
          cell->get_dof_indices(dofs);
          fe_values[displacement].get_function_symmetric_gradients(solution, strains);
          const auto points = history.get_data(cell);
          call.celent = cell->diameter() / std::sqrt(2.0);
          const int noel = static_cast<int>(cell->global_active_cell_index()) + 1;
          call.noel   = noel;
          cell_matrix = 0;
          cell_rhs    = 0;
          for (unsigned int q = 0; q < n_q; ++q)
            {
              PointHistory &h = *points[q];
              h.JxW = fe_values.JxW(q);
              // Abaqus plane-strain strain vector: eps11, eps22, eps33 = 0, gamma12.
              h.trial_strain = {strains[q][0][0], strains[q][1][1], 0.0, 2 * strains[q][0][1]};
              double dstran[4];
              for (unsigned int i = 0; i < 4; ++i)
                dstran[i] = h.trial_strain[i] - h.strain[i];
              h.trial_stress = h.stress;
              h.trial_statev = h.statev;
              std::fill(std::begin(ddsdde), std::end(ddsdde), 0.0);
              const Point<dim> x = fe_values.quadrature_point(q);
              call.coords[0] = x[0];
              call.coords[1] = x[1];
              const int npt = static_cast<int>(q) + 1;
              call.npt = npt;
              call.stran = h.strain.data();
              for (const double d : dstran)
                result.max_dstran = std::max(result.max_dstran, std::abs(d));
              std::vector<double> debug_row;
              if (debug_recording)
                {
                  debug_row = {double(debug_attempts_done), double(kinc), t, dtime, double(debug_iteration),
                               double(noel), double(npt), x[0], x[1]};
                  debug_row.insert(debug_row.end(), h.stress.begin(), h.stress.end());
                  debug_row.insert(debug_row.end(), h.strain.begin(), h.strain.end());
                  debug_row.insert(debug_row.end(), std::begin(dstran), std::end(dstran));
                  debug_row.insert(debug_row.end(), h.statev.begin(), h.statev.end());
                }
              call.stress = h.trial_stress.data();
              call.statev = h.trial_statev.data();
              call.ddsdde = ddsdde;
              call.dstran = dstran;
              const double pnewdt = call_plane_strain(library.umat, call);
              if (debug_recording)
                {
                  debug_row.insert(debug_row.end(), h.trial_stress.begin(), h.trial_stress.end());
                  debug_row.insert(debug_row.end(), h.trial_statev.begin(), h.trial_statev.end());
                  debug_row.insert(debug_row.end(), std::begin(ddsdde), std::end(ddsdde));
                  debug_row.push_back(std::min(pnewdt, 1e30));
                  debug_row.push_back(step_error_held ? 1.0 : 0.0);
                  for (double &v : debug_row)
                    if (!std::isfinite(v))
                      v = 1e300; // the CSV never holds NaN; a non-finite output shows as 1e300
                  debug_calls.add_row(debug_row);
                }
              if (pnewdt < 1)
                {
                  ++result.points_cut;
                  if (umat_status_index < 0 || h.trial_statev[std::size_t(umat_status_index)] != 1)
                    result.step_size_requests_only = false;
                }
              if (pnewdt < result.pnewdt)
                {
                  result.pnewdt = pnewdt;
                  std::ostringstream where;
                  where << "element " << noel << " point " << npt << " at (" << x[0] << ", " << x[1] << ")";
                  const std::string why = library.last_error_message();
                  if (!why.empty())
                    where << ": " << why;
                  // The project's library also reports its status in STATEV.
                  if (umat_status_index >= 0)
                    where << ", STATEV umat_status = " << h.trial_statev[std::size_t(umat_status_index)];
                  result.pnewdt_where = where.str();
                }
              // DDSDDE is Fortran column-major: DDSDDE(i, j) = ddsdde[i + 4 j].
              const bool frozen = par.freeze_tangent_after > 0 && debug_iteration > par.freeze_tangent_after;
              if (!frozen)
                for (unsigned int i = 0; i < 3; ++i)
                  for (unsigned int j = 0; j < 3; ++j)
                    h.tangent[3 * i + j] = ddsdde[in_plane[i] + 4 * in_plane[j]];
              // Newton/Tangent = perturbation: the derivative of the UMAT's own
              // stress update, column j from one more call with DSTRAN_j + step
              // (same start state). A perturbed call that asks for a smaller
              // step leaves the UMAT's DDSDDE for this point.
              if (perturbation_active && pnewdt >= 1 && !frozen)
                {
                  std::array<double, 9> fd{};
                  bool fd_ok = true;
                  for (unsigned int j = 0; j < 3 && fd_ok; ++j)
                    {
                      double dstran_p[4] = {dstran[0], dstran[1], dstran[2], dstran[3]};
                      dstran_p[in_plane[j]] += par.perturbation_step;
                      std::array<double, 4> stress_p = h.stress;
                      std::vector<double> statev_p = h.statev;
                      double ddsdde_p[16];
                      PlaneStrainUmatCall perturbed = call;
                      perturbed.stress = stress_p.data();
                      perturbed.statev = statev_p.data();
                      perturbed.ddsdde = ddsdde_p;
                      perturbed.dstran = dstran_p;
                      const double pnewdt_p = call_plane_strain(library.umat, perturbed);
                      fd_ok = pnewdt_p >= 1;
                      for (unsigned int i = 0; i < 3; ++i)
                        fd[3 * i + j] = (stress_p[in_plane[i]] - h.trial_stress[in_plane[i]]) / par.perturbation_step;
                    }
                  for (const double d : fd)
                    fd_ok = fd_ok && std::isfinite(d);
                  if (fd_ok)
                    h.tangent = fd;
                  else
                    ++perturbation_fallbacks;
                }
              // A tangent without in-plane deviatoric stiffness (a return to
              // the isotropic tip of a yield surface gives dq = 0 for any
              // deviatoric strain) makes K singular on a homogeneous
              // specimen. Only for the Newton matrix (never the residual, so
              // the converged answer is unchanged) such a point gets a small
              // deviatoric stiffness; convergence is then linear in the
              // deviatoric part, and the step log counts these points.
              {
                double *D = h.tangent.data();
                const double scale = std::max({std::abs(D[0]), std::abs(D[4]), std::abs(D[8])});
                const double dev = 0.5 * (D[0] - D[1] - D[3] + D[4]); // (1,-1,0) D (1,-1,0)^T / 2
                if (scale > 0 && std::abs(dev) < 1e-8 * scale && std::abs(D[8]) < 1e-8 * scale)
                  {
                    const double g = 1e-2 * scale;
                    D[0] += g;
                    D[4] += g;
                    D[1] -= g;
                    D[3] -= g;
                    D[8] += 0.5 * g;
                    ++regularized_points;
                  }
              }
              bool finite = true;
              for (const double s : h.trial_stress)
                finite = finite && std::isfinite(s);
              for (const double d : h.tangent)
                finite = finite && std::isfinite(d);
              if (!finite)
                result.step_size_requests_only = false;
              if (!finite && result.pnewdt >= 1)
                {
                  result.pnewdt       = 0.25;
                  result.pnewdt_where = "non-finite stress or tangent returned at element " +
                                        std::to_string(noel);
                }

              // B-matrix rows (eps11, eps22, gamma12) of each shape function.
              const double sigma[3] = {h.trial_stress[0], h.trial_stress[1], h.trial_stress[3]};
              const double JxW = fe_values.JxW(q);
              for (unsigned int i = 0; i < n_dofs; ++i)
                {
                  const unsigned int ci = fe.system_to_component_index(i).first;
                  const Tensor<1, dim> gi = fe_values.shape_grad(i, q);
                  const double Bi[3] = {ci == 0 ? gi[0] : 0.0, ci == 1 ? gi[1] : 0.0, ci == 0 ? gi[1] : gi[0]};
                  cell_rhs(i) -= (Bi[0] * sigma[0] + Bi[1] * sigma[1] + Bi[2] * sigma[2]) * JxW;
                  double DBi[3] = {0, 0, 0};  // D^T B_i: row i of K is B_i^T D B_j
                  for (unsigned int a = 0; a < 3; ++a)
                    for (unsigned int b = 0; b < 3; ++b)
                      DBi[b] += Bi[a] * h.tangent[3 * a + b];
                  for (unsigned int j = 0; j < n_dofs; ++j)
                    {
                      const unsigned int cj = fe.system_to_component_index(j).first;
                      const Tensor<1, dim> gj = fe_values.shape_grad(j, q);
                      const double Bj[3] = {cj == 0 ? gj[0] : 0.0, cj == 1 ? gj[1] : 0.0,
                                            cj == 0 ? gj[1] : gj[0]};
                      cell_matrix(i, j) += (DBi[0] * Bj[0] + DBi[1] * Bj[1] + DBi[2] * Bj[2]) * JxW;
                    }
                }
            }
          // Top force (virtual work with v) and its gradient g_e = K_e^T v_e.
          for (unsigned int i = 0; i < n_dofs; ++i)
            cell_v(i) = top_indicator[dofs[i]];
          for (unsigned int i = 0; i < n_dofs; ++i)
            top_force += -cell_rhs(i) * cell_v(i);
          cell_matrix.Tvmult(cell_g, cell_v);
          newton_constraints.distribute_local_to_global(cell_matrix, cell_rhs, dofs, tangent_matrix, residual);
          newton_constraints.distribute_local_to_global(cell_g, dofs, top_force_gradient);
        }
    tangent_matrix.compress(VectorOperation::add);
    residual.compress(VectorOperation::add);
    top_force_gradient.compress(VectorOperation::add);
    // External forces (condensed the same way).
    residual.add(lateral_traction, lateral_load);
    if (stage == Stage::isotropic)
      residual.add(top_traction, top_load);

    result.top_force = Utilities::MPI::sum(top_force, comm);
    // The smallest PNEWDT over all points and ranks decides, as in Abaqus.
    const double local_pnewdt = result.pnewdt;
    result.pnewdt = Utilities::MPI::min(result.pnewdt, comm);
    if (local_pnewdt != result.pnewdt)
      result.pnewdt_where.clear();
    result.step_size_requests_only = Utilities::MPI::min(result.step_size_requests_only ? 1 : 0, comm) == 1;
    assembly_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
  }

  // @sect3{Linear solver}
  //
  // The consistent tangent of a non-associated model is non-symmetric, so
  // the solver must not assume symmetry: a sparse direct LU (Trilinos Amesos
  // KLU, which also runs on several ranks by gathering the matrix on one of
  // them; or Amesos MUMPS, which factorizes in parallel with the matrix
  // distributed), or GMRES with algebraic multigrid for large meshes. The
  // factorization is kept for the second right-hand side of the bordered
  // system.
  //
  // A failed solve (a singular tangent: KLU's factorization refuses it; GMRES
  // that does not reach its tolerance) is a failed Newton iteration, and the
  // increment is cut as for a UMAT's PNEWDT < 1. Until session 39 the deal.II
  // exception ended the run with exit 1 and a stack trace (found with
  // Geometry/Width = 1e9 on the one-element scene: a 2e9:1 element).
  std::string BiaxialTest::solve_linear(TrilinosWrappers::MPI::Vector &x, const TrilinosWrappers::MPI::Vector &b,
                                        const bool factorize)
  {
    const auto start = std::chrono::steady_clock::now();
    std::string failure;
    try
      {
        solve_linear_system(x, b, factorize);
      }
    catch (const SolverControl::NoConvergence &e)
      {
        // (deal.II's text for this is a paragraph of advice; the log wants the numbers)
        failure = "GMRES did not reach its tolerance: residual " + format_g(e.last_residual) + " after " +
                  std::to_string(e.last_step) + " iteration(s)";
        amg_preconditioner.reset();
      }
    catch (const std::exception &e)
      {
        failure = short_message(e);
        // (a factorization or preconditioner that failed is not reused for the second right-hand side)
        direct_solver.reset();
        amg_preconditioner.reset();
      }
    solver_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (Utilities::MPI::max(failure.empty() ? 0 : 1, comm) > 0 && failure.empty())
      failure = "the linear solve failed on another rank";
    return failure;
  }

  void BiaxialTest::solve_linear_system(TrilinosWrappers::MPI::Vector &x, const TrilinosWrappers::MPI::Vector &b,
                                        const bool factorize)
  {
    if (par.linear_solver == "direct" || par.linear_solver == "mumps")
      {
        if (factorize || !direct_solver)
          {
            direct_control = std::make_unique<SolverControl>(1, 0);
            direct_solver  = std::make_unique<TrilinosWrappers::SolverDirect>(
              *direct_control, TrilinosWrappers::SolverDirect::AdditionalData(
                                 false, par.linear_solver == "mumps" ? "Amesos_Mumps" : "Amesos_Klu"));
            direct_solver->initialize(tangent_matrix);
          }
        direct_solver->solve(x, b);
      }
    else
      {
        if (factorize || !amg_preconditioner)
          {
            amg_preconditioner = std::make_unique<TrilinosWrappers::PreconditionAMG>();
            TrilinosWrappers::PreconditionAMG::AdditionalData data;
            std::vector<std::vector<bool>> modes;
            DoFTools::extract_constant_modes(dof_handler, ComponentMask(), modes);
            data.constant_modes = modes;
            data.elliptic       = true;
            data.higher_order_elements = par.degree > 1;
            amg_preconditioner->initialize(tangent_matrix, data);
          }
        // Preconditioned from the right, so that GMRES measures the true residual |b - K x|, the
        // quantity Linear tolerance bounds. deal.II's default, from the left, measures |P^-1 (b - K x)|,
        // which with AMG is in displacement units (~ residual / stiffness) while the bound is in force
        // units; until session 41 that stopped far too early wherever the AMG is not as good as an exact
        // inverse (the 12 610-dof shear band: 3 Newton iterations per elastic step against KLU's 2, the
        // peak 4e-11 off KLU's; now equal to 15 digits; on 4 x 6 cells the old solve was exact enough).
        SolverControl control(5000, std::max(1e-300, par.linear_tolerance * b.l2_norm()));
        SolverGMRES<TrilinosWrappers::MPI::Vector> gmres(
          control, SolverGMRES<TrilinosWrappers::MPI::Vector>::AdditionalData(200, /*right_preconditioning=*/true));
        x = 0;
        gmres.solve(tangent_matrix, x, b, *amg_preconditioner);
      }
  }

  // @sect3{One increment: Newton with a bordered system for constant p}
  //
  // On the constant-p path the lateral traction s is an extra global
  // unknown, with the extra equation
  //   c(u, s) = sigma_1(u) + s - 2 p0 = 0,   sigma_1 = -(v . F_int)/W,
  // rather than a nested update (solve for u at fixed s, then correct s):
  // the bordered Newton keeps the quadratic rate of the whole system and
  // needs no outer loop. The linearized system
  //   K du - b ds = R,   (g . du)/W - ds = c,   g = K^T v,
  // is solved by block elimination with the one factorization of K:
  //   K du1 = R, K du2 = b, ds = (c - g.du1/W) / (g.du2/W - 1), du = du1 + ds du2.
  // (Here R = F_ext - F_int, so the Newton update solves K du = R.)
  BiaxialTest::IncrementResult BiaxialTest::solve_increment(const double t_new, const double dt,
                                                            const double target_top, const double target_lateral,
                                                            const double delta_top, const int kinc)
  {
    IncrementResult out;
    const bool bordered = stage == Stage::shearing && par.path == "constant p";
    top_traction = target_top;
    if (!bordered)
      lateral_traction = target_lateral;

    // Predictor: the previous increment scaled to this one (when there is
    // one in the same stage), then the prescribed top displacement exactly.
    TrilinosWrappers::MPI::Vector u(owned_dofs, comm), du(owned_dofs, comm), du2(owned_dofs, comm);
    u = solution_old;
    if (have_previous_increment)
      {
        TrilinosWrappers::MPI::Vector prev(owned_dofs, comm);
        prev = solution_previous_step;
        TrilinosWrappers::MPI::Vector incr(owned_dofs, comm);
        incr = u;
        incr -= prev;
        u.add(dt / previous_dt, incr);
        if (bordered)
          lateral_traction = lateral_traction_old + (dt / previous_dt) * (lateral_traction_old - lateral_traction_previous);
      }
    else
      {
        // No previous increment (start of shearing, after refinement): an
        // affine field that takes the top displacement increment uniformly
        // over the height. Moving the top nodes alone would concentrate the
        // whole increment in the top row of cells and could make Newton
        // start far outside its region of convergence.
        if (stage == Stage::shearing)
          {
            for (const auto &[dof, y] : owned_y_dofs)
              u[dof] -= delta_top * y / par.height;
            u.compress(VectorOperation::insert);
          }
        if (bordered)
          lateral_traction = lateral_traction_old;
      }
    if (stage == Stage::shearing)
      {
        TrilinosWrappers::MPI::Vector u_old_owned(owned_dofs, comm);
        u_old_owned = solution_old;
        for (const auto &[dof, value] : top_dofs)
          if (owned_dofs.is_element(dof))
            u[dof] = u_old_owned[dof] - delta_top;
        u.compress(VectorOperation::insert);
      }
    solution = u;

    const double force_scale = par.confining_pressure * par.width;
    if (par.tangent == "perturbation")
      perturbation_active = t_new - dt >= par.perturbation_from - 1e-12;
    // Debug/UMAT call log: record this attempt if it is one of those asked for.
    debug_recording = !par.debug_call_log.empty() && t_new - dt >= par.debug_from_time - 1e-12 &&
                      debug_attempts_done < par.debug_attempts;
    struct EndOfAttempt
    {
      BiaxialTest &self;
      ~EndOfAttempt()
      {
        if (self.debug_recording)
          {
            ++self.debug_attempts_done;
            self.debug_recording = false;
            if (self.debug_attempts_done == self.par.debug_attempts)
              self.write_debug_logs(); // as soon as complete: a run that stalls later still has them
          }
      }
    } end_of_attempt{*this};
    double du_max = 0, ds_applied = 0;
    // Line search state: the last accepted iterate, its residual and update.
    TrilinosWrappers::MPI::Vector u_accepted(owned_dofs, comm), du_accepted(owned_dofs, comm);
    double r_accepted = std::numeric_limits<double>::infinity(), lateral_accepted = lateral_traction,
           ds_accepted = 0, alpha = 1;
    unsigned int backtracks = 0;
    for (unsigned int it = 0; it <= par.max_newton_iterations; ++it)
      {
        debug_iteration = it;
        out.iterations  = it;
        const AssemblyResult a = assemble(t_new, dt, kinc);
        if (par.line_search_steps > 0 && it > 0)
          {
            // Backtrack while the update raised the residual (Armijo on |R|) or
            // made a UMAT call fail; the iteration is repeated at the shorter step.
            double r_trial = std::numeric_limits<double>::infinity();
            if (a.pnewdt >= 1)
              {
                const double sigma_1 = -a.top_force / par.width;
                const double c = bordered ? sigma_1 + lateral_traction - 2 * par.confining_pressure : 0.0;
                r_trial = std::sqrt(std::pow(residual.l2_norm(), 2) + std::pow(c * par.width, 2)) / force_scale;
              }
            if (!(r_trial <= (1 - 1e-4 * alpha) * r_accepted) && backtracks < par.line_search_steps)
              {
                ++backtracks;
                ++line_search_backtracks;
                alpha *= 0.5;
                u = u_accepted;
                u.add(alpha, du_accepted);
                solution = u;
                lateral_traction = lateral_accepted + alpha * ds_accepted;
                --it;
                continue;
              }
          }
        backtracks = 0;
        alpha      = 1;
        if (debug_recording)
          {
            const double sigma_1 = -a.top_force / par.width;
            const double c = bordered ? sigma_1 + lateral_traction - 2 * par.confining_pressure : 0.0;
            const double rf = residual.l2_norm() / force_scale, rc = c * par.width / force_scale;
            const double rt = std::sqrt(rf * rf + rc * rc);
            debug_newton.add_row({double(debug_attempts_done), double(kinc), t_new, dt, double(it),
                                  std::isfinite(rt) ? rt : 1e300, std::isfinite(rf) ? rf : 1e300,
                                  std::isfinite(rc) ? rc : 1e300, a.max_dstran, double(a.points_cut), du_max,
                                  ds_applied, lateral_traction});
          }
        if (a.pnewdt < 1)
          {
            out.pnewdt            = a.pnewdt;
            out.step_size_request = a.step_size_requests_only;
            out.reason = "UMAT returned PNEWDT = " + format_g(a.pnewdt) +
                         (a.pnewdt_where.empty() ? std::string() : " (" + a.pnewdt_where + ")");
            return out;
          }
        const double sigma_1 = -a.top_force / par.width;
        const double c = bordered ? sigma_1 + lateral_traction - 2 * par.confining_pressure : 0.0;
        const double r = std::sqrt(std::pow(residual.l2_norm(), 2) + std::pow(c * par.width, 2)) / force_scale;
        if (!std::isfinite(r))
          {
            out.pnewdt = 0.5;
            out.reason = "non-finite residual";
            return out;
          }
        const bool converged = r < par.residual_tolerance;
        newton_log.add_row({double(curve.n_rows()), t_new, double(static_cast<int>(stage)), double(it), r,
                            converged ? 1.0 : 0.0});
        ++step_newton;
        if (converged)
          {
            out.converged = true;
            return out;
          }
        if (it == par.max_newton_iterations)
          break;
        r_accepted       = r;
        u_accepted       = solution;
        lateral_accepted = lateral_traction;
        std::string solve_failure = solve_linear(du, residual, true);
        const double lateral_traction_before_update = lateral_traction;
        if (bordered && solve_failure.empty())
          solve_failure = solve_linear(du2, lateral_load, false);
        if (!solve_failure.empty())
          {
            out.pnewdt = 0.5;
            out.reason = "linear solver failed (" + solve_failure + ")";
            return out;
          }
        if (bordered)
          {
            const double g_du1 = top_force_gradient * du, g_du2 = top_force_gradient * du2;
            const double ds = (c - g_du1 / par.width) / (g_du2 / par.width - 1.0);
            du.add(ds, du2);
            lateral_traction += ds;
          }
        newton_constraints.distribute(du);
        du_max      = du.linfty_norm();
        ds_applied  = bordered ? lateral_traction - lateral_traction_before_update : 0.0;
        du_accepted = du;
        ds_accepted = ds_applied;
        u = solution;
        u += du;
        solution = u;
      }
    out.pnewdt = 0.5;
    out.reason = "Newton did not converge in " + std::to_string(par.max_newton_iterations) + " iterations";
    return out;
  }

  // Plastic work of one point over the increment (midpoint rule):
  // dW_p = p deps_v_p + q deps_q_p, with p, q the model's invariants
  // (compression positive) of the mean of the start and end stresses. This
  // is sigma : d eps^p exactly when the flow is written through the
  // invariants, as the project's models do (p and q are homogeneous of
  // degree one in sigma).
  double BiaxialTest::plastic_work_of(const PointHistory &h) const
  {
    std::array<double, 4> s{};
    for (unsigned int i = 0; i < 4; ++i)
      s[i] = 0.5 * (h.stress[i] + h.trial_stress[i]);
    double p = 0, q = 0;
    if (par.work_invariants == "plane_2d")
      {
        p = -(s[0] + s[1]) / 2;
        q = std::sqrt(std::pow(s[0] - s[1], 2) + 4 * s[3] * s[3]);
      }
    else
      {
        p = -(s[0] + s[1] + s[2]) / 3;
        const double m = -p;
        const double j2 = 0.5 * (std::pow(s[0] - m, 2) + std::pow(s[1] - m, 2) + std::pow(s[2] - m, 2)) + s[3] * s[3];
        q = std::sqrt(3 * j2);
      }
    const double d_v = h.trial_statev[eps_v_p_index] - h.statev[eps_v_p_index];
    const double d_q = h.trial_statev[eps_q_p_index] - h.statev[eps_q_p_index];
    return (p * d_v + q * d_q) * h.JxW;
  }

  void BiaxialTest::accept_increment()
  {
    double work = 0;
    for (const auto &cell : triangulation.active_cell_iterators())
      if (cell->is_locally_owned())
        for (auto &h : history.get_data(cell))
          {
            if (track_plastic_work)
              work += plastic_work_of(*h);
            h->stress = h->trial_stress;
            h->strain = h->trial_strain;
            h->statev = h->trial_statev;
          }
    if (track_plastic_work)
      plastic_work += Utilities::MPI::sum(work, comm);
  }

  void BiaxialTest::restore_increment() { solution = solution_old; }

  // @sect3{Load stepping with step cutting}
  //
  // A nominal load step goes from the current load to a target. It is
  // covered by one or more increments: when a UMAT call returns PNEWDT < 1
  // (or Newton fails), the increment is abandoned, the state of its start
  // restored, and it is retried with dt multiplied by PNEWDT (at least 0.1,
  // at most 0.5), as Abaqus/Standard does. After a cut the increment grows
  // again: once Loading/Step growth after increments in a row have converged,
  // it is multiplied by Loading/Step growth factor (Abaqus/Standard: after two
  // consecutive easy increments, x 1.5), never beyond the nominal load step
  // nor past its end. (Sessions 1-5 kept the cut size to the end of the load
  // step; Step growth after = 0 restores that.)
  bool BiaxialTest::advance(const double t_target, const double top_target, const double lateral_target,
                            const double top_displacement_step, const unsigned int step, const double nominal_span)
  {
    const double t0 = time, top0 = top_traction, lat0 = lateral_traction;
    const double load_step = nominal_span > 0 ? nominal_span : t_target - t0;
    double t = t0, fraction_step = 1.0;
    unsigned int consecutive_cuts = 0, converged_since_change = 0;
    while (t < t_target - 1e-14 * std::max(1.0, t_target))
      {
        const double dt = std::min(fraction_step * (t_target - t0), t_target - t);
        const double t_new = t + dt;
        const double lambda = (t_new - t0) / (t_target - t0);
        const double lambda_old = (t - t0) / (t_target - t0);
        const double top = top0 + lambda * (top_target - top0);
        const double lat = lat0 + lambda * (lateral_target - lat0);
        ++kinc_counter;
        const IncrementResult r =
          solve_increment(t_new, dt, top, lat, (lambda - lambda_old) * top_displacement_step, int(kinc_counter));
        if (!r.converged)
          {
            // (not on a step size request: an increment the UMAT asked to cut with its result kept,
            // e.g. by the step error control, says nothing about the tangent)
            if (par.tangent == "automatic" && !perturbation_active && r.iterations > 0 && !r.step_size_request)
              {
                perturbation_active = true;
                pcout << "  step " << step << ": Newton/Tangent = automatic: the increment failed after " << r.iterations
                      << " Newton iteration(s) with the UMAT's DDSDDE; the perturbation tangent is used from now on\n";
              }
            restore_increment();
            top_traction = top0 + lambda_old * (top_target - top0);
            if (stage == Stage::isotropic || par.path != "constant p")
              lateral_traction = lat0 + lambda_old * (lateral_target - lat0);
            else
              lateral_traction = lateral_traction_old;
            ++step_cuts;
            ++total_cuts;
            if (++consecutive_cuts > par.max_cuts)
              {
                pcout << "  step " << step << ": giving up after " << par.max_cuts << " cuts (" << r.reason << ")\n";
                return false;
              }
            const double factor = std::clamp(r.pnewdt, 0.1, 0.5);
            fraction_step = dt / (t_target - t0) * factor;
            // Without a floor, a scene where tiny increments converge now and then (points
            // flipping between the branches of the kink at the tip of the surface) cuts and
            // grows for ever at one point of the load path; Abaqus stops there too.
            const double of_load_step = fraction_step * (t_target - t0) / load_step;
            if (of_load_step < par.min_increment)
              {
                pcout << "  step " << step << ": giving up: the increment from t = " << t << " would be cut to "
                      << of_load_step << " of the load step, below Loading/Minimum increment = " << par.min_increment
                      << " (" << r.reason << ")\n";
                return false;
              }
            converged_since_change = 0;
            pcout << "  step " << step << ": increment t = " << t << " -> " << t_new << " abandoned: " << r.reason
                  << "; retrying with dt x " << factor << "\n";
            continue;
          }
        consecutive_cuts = 0;
        if (fraction_step < 1 && par.growth_after > 0 && ++converged_since_change >= par.growth_after)
          {
            fraction_step          = std::min(1.0, fraction_step * par.growth_factor);
            converged_since_change = 0;
            ++step_growths;
          }
        accept_increment();
        solution_previous_step = solution_old;
        solution_old           = solution;
        lateral_traction_previous = lateral_traction_old;
        lateral_traction_old   = lateral_traction;
        have_previous_increment = true;
        previous_dt             = dt;
        t                       = t_new;
        time                    = t;
      }
    time = t_target;
    return true;
  }

  double BiaxialTest::boundary_mean_displacement(const types::boundary_id id, const unsigned int component) const
  {
    FEFaceValues<dim> fe_face(fe, face_quadrature, update_values | update_JxW_values);
    std::vector<Vector<double>> values(face_quadrature.size(), Vector<double>(dim));
    double integral = 0, length = 0;
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        for (const auto &face : cell->face_iterators())
          if (face->at_boundary() && face->boundary_id() == id)
            {
              fe_face.reinit(cell, face);
              fe_face.get_function_values(solution, values);
              for (unsigned int q = 0; q < face_quadrature.size(); ++q)
                {
                  integral += values[q][component] * fe_face.JxW(q);
                  length += fe_face.JxW(q);
                }
            }
    return Utilities::MPI::sum(integral, comm) / Utilities::MPI::sum(length, comm);
  }

  // @sect3{Results of a step}
  //
  // The curve is what a laboratory would measure at the boundary: sigma_1
  // from the top force, sigma_3 the applied lateral traction, eps_1 and eps_3
  // from the mean boundary displacements; sigma_2 and the state variables
  // are volume averages. Soil-mechanics signs (compression positive) as in
  // docs/csv_schema.md.
  void BiaxialTest::record_row(const unsigned int /*step*/)
  {
    // Top force from the converged state (assembled once more, cheap).
    double top_force = 0, volume = 0, sigma_zz = 0;
    std::vector<double> state_sum(card.state_index.size(), 0.0);
    {
      FEValues<dim> fe_values(fe, quadrature, update_gradients | update_JxW_values);
      std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
      for (const auto &cell : dof_handler.active_cell_iterators())
        if (cell->is_locally_owned())
          {
            fe_values.reinit(cell);
            cell->get_dof_indices(dofs);
            const auto points = history.get_data(cell);
            for (unsigned int q = 0; q < quadrature.size(); ++q)
              {
                const PointHistory &h = *points[q];
                const double JxW = fe_values.JxW(q);
                volume += JxW;
                sigma_zz += h.stress[2] * JxW;
                unsigned int k = 0;
                for (const auto &[name, index] : card.state_index)
                  state_sum[k++] += h.statev[index] * JxW;
                for (unsigned int i = 0; i < fe.n_dofs_per_cell(); ++i)
                  {
                    const double v = top_indicator[dofs[i]];
                    if (v == 0)
                      continue;
                    const unsigned int ci = fe.system_to_component_index(i).first;
                    const Tensor<1, dim> gi = fe_values.shape_grad(i, q);
                    const double Bi[3] = {ci == 0 ? gi[0] : 0.0, ci == 1 ? gi[1] : 0.0, ci == 0 ? gi[1] : gi[0]};
                    top_force += v * (Bi[0] * h.stress[0] + Bi[1] * h.stress[1] + Bi[2] * h.stress[3]) * JxW;
                  }
              }
          }
    }
    top_force = Utilities::MPI::sum(top_force, comm);
    volume    = Utilities::MPI::sum(volume, comm);
    sigma_zz  = Utilities::MPI::sum(sigma_zz, comm);
    for (double &s : state_sum)
      s = Utilities::MPI::sum(s, comm) / volume;

    const double eps_1 = -boundary_mean_displacement(3, 1) / par.height;
    const double eps_3 = -(boundary_mean_displacement(1, 0) - boundary_mean_displacement(0, 0)) / par.width;
    const double sigma_1 = stage == Stage::isotropic ? top_traction : -top_force / par.width;
    const double sigma_3 = lateral_traction;
    const double eps_v = eps_1 + eps_3;
    // Work of the boundary tractions per unit thickness, trapezoidal in the
    // recorded steps: uniform tractions on the sides and a rigid top, so
    // W = V (sigma_1 d eps_1 + sigma_3 d eps_3) with the mean boundary strains.
    if (curve.n_rows() > 0)
      {
        const std::size_t last = curve.n_rows() - 1;
        external_work += par.width * par.height *
                         (0.5 * (sigma_1 + curve.at(last, "sigma_1")) * (eps_1 - curve.at(last, "eps_1")) +
                          0.5 * (sigma_3 + curve.at(last, "sigma_3")) * (eps_3 - curve.at(last, "eps_3")));
      }
    std::vector<double> row = {time, eps_1, eps_3, eps_v, sigma_1, sigma_3, 0.5 * (sigma_1 + sigma_3),
                               sigma_1 - sigma_3, sigma_1 / sigma_3, par.e0 - (1 + par.e0) * eps_v,
                               -sigma_zz / volume, external_work};
    if (track_plastic_work)
      row.push_back(plastic_work);
    row.insert(row.end(), state_sum.begin(), state_sum.end());
    row.push_back(double(static_cast<int>(stage)));
    row.push_back(double(step_newton));
    row.push_back(double(step_cuts));
    row.push_back(double(dof_handler.n_dofs()));
    curve.add_row(row);
  }

  // @sect3{Adaptive refinement with history transfer}
  //
  // Where the shear band forms the displacement gradient jumps across cell
  // faces, so the Kelly indicator of the displacement finds it without
  // knowing which state variable of the model is a plastic strain. Marked
  // cells are refined (never coarsened). The solution is interpolated; the
  // converged history of each new quadrature point is copied from the
  // nearest quadrature point of its parent. Copying, unlike an L2 projection
  // of stress and state variables, keeps every state one that the model
  // produced, hence admissible (inside its yield surface); a projection mixes
  // stresses and hardening variables of different points and can leave a
  // point outside the surface, which the UMAT then rightly refuses. STRAN is
  // reset to eps(u_h) on the new points so that the next DSTRAN is a true
  // increment; the next increment's Newton iterations remove the small
  // imbalance. The triangulation does not repartition itself after
  // refinement, so children stay on their parent's rank and the copy is local.
  void BiaxialTest::refine_mesh()
  {
    Vector<float> indicator = refinement_indicator_of_state();
    parallel::distributed::GridRefinement::refine_and_coarsen_fixed_number(triangulation, indicator,
                                                                            par.refine_fraction, 0.0);
    for (const auto &cell : triangulation.active_cell_iterators())
      if (cell->is_locally_owned() && cell->level() >= int(par.max_level))
        cell->clear_refine_flag();
    transfer_and_setup_after_refinement();
  }

  Vector<float> BiaxialTest::refinement_indicator_of_state() const
  {
    Vector<float> indicator(triangulation.n_active_cells());
    const auto plastic = card.state_index.find("eps_q_p");
    if (par.refinement_indicator == "plastic strain" && plastic != card.state_index.end())
      {
        // Cell average of the plastic shear strain times the cell size: the
        // band's cells are marked first, and among them the larger ones.
        for (const auto &cell : triangulation.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              double sum = 0;
              for (const auto &h : history.get_data(cell))
                sum += h->statev[plastic->second];
              indicator[cell->active_cell_index()] =
                float(sum / quadrature.size() * cell->diameter());
            }
      }
    else
      KellyErrorEstimator<dim>::estimate(dof_handler, QGauss<dim - 1>(par.degree + 1), {}, solution, indicator,
                                         ComponentMask(), nullptr, numbers::invalid_unsigned_int,
                                         triangulation.locally_owned_subdomain());
    return indicator;
  }

  // Restart strategy: refine where the end state of the last pass asks for
  // it, forget all history, and let run() start the load path again.
  void BiaxialTest::refine_for_restart()
  {
    Vector<float> indicator = refinement_indicator_of_state();
    parallel::distributed::GridRefinement::refine_and_coarsen_fixed_number(triangulation, indicator,
                                                                            par.refine_fraction, 0.0);
    for (const auto &cell : triangulation.active_cell_iterators())
      if (cell->is_locally_owned() && cell->level() >= int(par.max_level))
        cell->clear_refine_flag();
    triangulation.prepare_coarsening_and_refinement();
    triangulation.execute_coarsening_and_refinement();
    history.clear();
    ++refinements_done;
    pcout << "  restart " << refinements_done << ": refined to " << triangulation.n_global_active_cells()
          << " cells; the load path starts again\n";
  }

  void BiaxialTest::transfer_and_setup_after_refinement()
  {

    parallel::distributed::SolutionTransfer<dim, TrilinosWrappers::MPI::Vector> transfer(dof_handler);
    triangulation.prepare_coarsening_and_refinement();
    const std::vector<const TrilinosWrappers::MPI::Vector *> old = {&solution_old, &solution_previous_step};
    transfer.prepare_for_coarsening_and_refinement(old);
    triangulation.execute_coarsening_and_refinement();

    setup_system();
    // Both the converged solution and the one before it, so that the
    // predictor of the next increment still extrapolates.
    TrilinosWrappers::MPI::Vector u(owned_dofs, comm), u_previous(owned_dofs, comm);
    std::vector<TrilinosWrappers::MPI::Vector *> interpolated = {&u, &u_previous};
    transfer.interpolate(interpolated);
    hanging_constraints.distribute(u);
    hanging_constraints.distribute(u_previous);
    solution_old = u;
    solution     = u;
    solution_previous_step = u_previous;

    // History of new cells: nearest parent point (in the parent's reference cell).
    const auto &points_ref = quadrature.get_points();
    for (const auto &cell : triangulation.active_cell_iterators())
      if (cell->is_locally_owned() && !history.try_get_data(cell))
        {
          const auto parent = cell->parent();
          const auto parent_points = history.get_data(parent);
          unsigned int child = 0;
          while (parent->child(child) != cell)
            ++child;
          history.initialize(cell, quadrature.size());
          const auto points = history.get_data(cell);
          for (unsigned int q = 0; q < quadrature.size(); ++q)
            {
              const Point<dim> in_parent = GeometryInfo<dim>::child_to_cell_coordinates(points_ref[q], child);
              unsigned int nearest = 0;
              for (unsigned int k = 1; k < quadrature.size(); ++k)
                if (in_parent.distance(points_ref[k]) < in_parent.distance(points_ref[nearest]))
                  nearest = k;
              *points[q] = *parent_points[nearest];
            }
        }
    for (const auto &cell : triangulation.cell_iterators())
      if (cell->has_children() && history.try_get_data(cell))
        history.erase(cell);

    FEValues<dim> fe_values(fe, quadrature, update_gradients);
    std::vector<SymmetricTensor<2, dim>> strains(quadrature.size());
    const FEValuesExtractors::Vector displacement(0);
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fe_values.reinit(cell);
          fe_values[displacement].get_function_symmetric_gradients(solution, strains);
          const auto points = history.get_data(cell);
          for (unsigned int q = 0; q < quadrature.size(); ++q)
            points[q]->strain = {strains[q][0][0], strains[q][1][1], 0.0, 2 * strains[q][0][1]};
        }
    ++refinements_done;
    pcout << "  refinement " << refinements_done << ": " << triangulation.n_global_active_cells() << " cells, "
          << dof_handler.n_dofs() << " dofs\n";
  }

  // @sect3{Output: VTU for ParaView, a PNG map of the band}
  //
  // Cell averages of the stress (tension positive, Pa, as the UMAT returns
  // it), p and q (compression positive), the named state variables, the
  // total shear strain gamma = eps_1 - eps_3 of the cell, and the direction of
  // the major principal compression. In the microstructural model the
  // contact-fabric anisotropy Delta N_q / N = b q/p (eq. 8) is coaxial with
  // sigma_1, so this direction, scaled by q/p, is the model's predicted
  // principal fabric direction (fabric_x, fabric_y).
  namespace
  {
    // A double as VTU stores it: out-of-range values become +-infinity
    // explicitly (the conversion of an out-of-range double to float is
    // undefined in C++), NaN stays NaN; the check before writing sees both.
    float single_precision(const double x)
    {
      if (std::isfinite(x) && std::abs(x) > double(std::numeric_limits<float>::max()))
        return x > 0 ? std::numeric_limits<float>::infinity() : -std::numeric_limits<float>::infinity();
      return static_cast<float>(x);
    }

    struct CellSummary
    {
      double sxx = 0, syy = 0, sxy = 0, szz = 0, gamma = 0;
      std::vector<double> state;
    };
  } // namespace

  // The VTU files of an earlier run in the same output directory (the names
  // write_vtu gives: biaxial_<step>.<rank>.vtu and biaxial_<step>.pvtu) are
  // removed before the first is written, so that the directory's series is
  // this run's alone: a step this run refuses, or one it does not reach, must
  // not show an older run's picture. Other files are left alone.
  void BiaxialTest::remove_stale_vtu()
  {
    unsigned int removed = 0;
    if (Utilities::MPI::this_mpi_process(comm) == 0)
      {
        static const std::regex vtu_name(R"(biaxial_[0-9]{4,}\.([0-9]+\.vtu|pvtu))");
        std::error_code ec;
        std::vector<fs::path> stale;
        if (fs::is_directory(par.output_directory, ec))
          for (const auto &entry : fs::directory_iterator(par.output_directory, ec))
            if (entry.is_regular_file(ec) && std::regex_match(entry.path().filename().string(), vtu_name))
              stale.push_back(entry.path());
        for (const auto &f : stale)
          removed += fs::remove(f, ec) ? 1 : 0;
      }
    // (the other ranks write their pieces only after this)
    removed = Utilities::MPI::sum(removed, comm);
    if (removed > 0)
      pcout << "  removed " << removed << " VTU file(s) of an earlier run from " << par.output_directory << "\n";
  }

  void BiaxialTest::write_vtu(const unsigned int step)
  {
    const unsigned int n = triangulation.n_active_cells();
    std::vector<Vector<float>> fields;
    std::vector<std::string> names = {"sigma_xx", "sigma_yy", "sigma_xy", "sigma_zz", "p", "q",
                                      "shear_strain", "fabric_x", "fabric_y", "subdomain"};
    for (const auto &[name, index] : card.state_index)
      names.push_back(name);
    fields.assign(names.size(), Vector<float>(n));
    FEValues<dim> fe_values(fe, quadrature, update_gradients | update_JxW_values);
    std::vector<SymmetricTensor<2, dim>> strains(quadrature.size());
    const FEValuesExtractors::Vector displacement(0);
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fe_values.reinit(cell);
          fe_values[displacement].get_function_symmetric_gradients(solution, strains);
          const auto points = history.get_data(cell);
          double vol = 0;
          std::vector<double> s(4, 0.0), st(card.state_index.size(), 0.0);
          double gamma = 0;
          for (unsigned int q = 0; q < quadrature.size(); ++q)
            {
              const double JxW = fe_values.JxW(q);
              vol += JxW;
              for (unsigned int i = 0; i < 4; ++i)
                s[i] += points[q]->stress[i] * JxW;
              unsigned int k = 0;
              for (const auto &[name, index] : card.state_index)
                st[k++] += points[q]->statev[index] * JxW;
              const auto &e = strains[q];
              gamma += std::sqrt(std::pow(e[0][0] - e[1][1], 2) + 4 * e[0][1] * e[0][1]) * JxW;
            }
          for (auto &x : s)
            x /= vol;
          const unsigned int c = cell->active_cell_index();
          const double sxx = s[0], syy = s[1], sxy = s[3];
          const double p = -(sxx + syy) / 2, q = std::sqrt(std::pow(sxx - syy, 2) + 4 * sxy * sxy);
          // Major principal compression = most negative eigenvalue direction.
          const double angle = 0.5 * std::atan2(2 * sxy, sxx - syy) + M_PI / 2;
          const double ratio = p > 0 ? q / p : 0.0;
          const std::vector<double> v = {sxx, syy, sxy, s[2], p, q, gamma / vol, ratio * std::cos(angle),
                                         ratio * std::sin(angle), double(triangulation.locally_owned_subdomain())};
          for (unsigned int i = 0; i < v.size(); ++i)
            fields[i][c] = single_precision(v[i]);
          for (unsigned int k = 0; k < st.size(); ++k)
            fields[v.size() + k][c] = single_precision(st[k] / vol);
        }
    DataOut<dim> data_out;
    data_out.attach_dof_handler(dof_handler);
    std::vector<std::string> u_names(dim, "displacement");
    std::vector<DataComponentInterpretation::DataComponentInterpretation> interpretation(
      dim, DataComponentInterpretation::component_is_part_of_vector);
    data_out.add_data_vector(solution, u_names, DataOut<dim>::type_dof_data, interpretation);
    for (unsigned int i = 0; i < names.size(); ++i)
      data_out.add_data_vector(fields[i], names[i], DataOut<dim>::type_cell_data);
    data_out.build_patches(par.degree);

    // Nothing non-finite is written. VTU holds the patch values in single
    // precision (deal.II's patches are float), so a value that is finite in
    // double but beyond 3.4e38 is infinite in the file: the values checked are
    // the patches themselves (the displacement at every output point, the
    // cell fields, the point coordinates). Rows of a patch are the dof data
    // (the dim displacement components) and then the cell data, in the order
    // they were added. The counts are summed over the ranks, so that all ranks
    // take the same decision.
    std::vector<std::string> row_names;
    for (unsigned int d = 0; d < dim; ++d)
      row_names.push_back(std::string("displacement_") + char('x' + d));
    row_names.insert(row_names.end(), names.begin(), names.end());
    // The coordinates: the mapped points of a curved patch are rows after the
    // fields; the vertices are the patch corners. Each is counted once per
    // point or vertex, not per component.
    const std::size_t coordinates = row_names.size(), vertices = row_names.size() + 1;
    row_names.push_back("point coordinates");
    row_names.push_back("patch vertex coordinates");
    std::vector<unsigned int> non_finite(row_names.size(), 0), non_finite_all(row_names.size(), 0);
    unsigned int points = 0, n_vertices = 0;
    for (const auto &patch : data_out.get_patches())
      {
        points += patch.data.n_cols();
        for (unsigned int k = 0; k < patch.data.n_cols(); ++k)
          {
            bool coordinate_bad = false;
            for (unsigned int r = 0; r < patch.data.n_rows(); ++r)
              if (!std::isfinite(patch.data(r, k)))
                {
                  if (r < coordinates)
                    ++non_finite[r];
                  else
                    coordinate_bad = true;
                }
            non_finite[coordinates] += coordinate_bad ? 1 : 0;
          }
        for (const auto &vertex : patch.vertices)
          {
            ++n_vertices;
            bool vertex_bad = false;
            for (unsigned int d = 0; d < dim; ++d)
              vertex_bad = vertex_bad || !std::isfinite(single_precision(vertex[d]));
            non_finite[vertices] += vertex_bad ? 1 : 0;
          }
      }
    Utilities::MPI::sum(non_finite, comm, non_finite_all);
    const unsigned int points_all = Utilities::MPI::sum(points, comm);
    const unsigned int vertices_all = Utilities::MPI::sum(n_vertices, comm);

    // The names deal.II's write_vtu_with_pvtu_record(dir, "biaxial", step,
    // comm, 4) gave (n_groups = 0: one piece per rank): the step padded to 4
    // digits, the rank to the digits of the largest rank.
    const unsigned int rank = Utilities::MPI::this_mpi_process(comm);
    const unsigned int ranks = Utilities::MPI::n_mpi_processes(comm);
    const std::string stem = "biaxial_" + Utilities::int_to_string(step, 4);
    std::vector<std::string> pieces;
    for (unsigned int r = 0; r < ranks; ++r)
      pieces.push_back(stem + "." + Utilities::int_to_string(r, Utilities::needed_digits(ranks - 1)) + ".vtu");

    std::ostringstream refused;
    for (std::size_t r = 0; r < row_names.size(); ++r)
      if (non_finite_all[r] > 0)
        refused << (refused.tellp() > 0 ? ", " : "") << "field '" << row_names[r] << "' at " << non_finite_all[r]
                << " of " << (r == vertices ? vertices_all : points_all)
                << (r == vertices ? " patch vertices" : " output points");
    if (refused.tellp() > 0)
      {
        const std::string why = "step " + std::to_string(step) + (step == final_vtu_step ? " (end of the run)" : "") +
                                ": " + stem + ".pvtu not written: " + refused.str() +
                                " not finite in single precision (|x| > 3.4e38 is infinite in a VTU)";
        pcout << "  " << why << "\n";
        if (vtu_refused++ == 0)
          first_vtu_refusal = why;
        return;
      }

    // Each rank's piece through a temporary and a rename; the record only
    // when every rank has renamed its piece (the sum over the ranks returns
    // on no rank before all have entered it), likewise. A failure on one rank
    // is made known to all, which then stop together.
    const fs::path dir(par.output_directory);
    auto stop_if_any_failed = [&](const std::string &error, const std::string &file) {
      if (Utilities::MPI::max(error.empty() ? 0u : 1u, comm) == 0)
        return;
      // no piece of this step stays without its record
      std::error_code ignored;
      if (fs::is_regular_file(dir / pieces[rank], ignored))
        fs::remove(dir / pieces[rank], ignored);
      throw std::runtime_error("step " + std::to_string(step) + ": " + file + " not written: " +
                               (error.empty() ? "writing failed on another rank" : error));
    };
    std::string error;
    try
      {
        write_file_atomically(dir / pieces[rank], [&](std::ostream &out) { data_out.write_vtu(out); });
      }
    catch (const std::exception &e)
      {
        error = e.what();
      }
    stop_if_any_failed(error, error.empty() ? stem + " VTU" : pieces[rank]);
    if (rank == 0)
      try
        {
          write_file_atomically(dir / (stem + ".pvtu"),
                                [&](std::ostream &out) { data_out.write_pvtu_record(out, pieces); });
        }
      catch (const std::exception &e)
        {
          error = e.what();
        }
    stop_if_any_failed(error, error.empty() ? stem + " VTU" : stem + ".pvtu");
  }

  // The PNG: every active cell as a filled rectangle coloured by its total
  // shear strain (gnuplot boxxyerror with a palette), from a CSV of cell
  // values gathered on rank 0; a second map of the plastic shear strain
  // eps_q_p when the model reports it.
  //
  // The band is then measured from the cells: those whose plastic shear
  // strain (else total shear strain) is at least half the largest value form
  // the band; the principal axis of their strain-weighted second moment gives
  // its inclination to the horizontal (the sigma_3 direction), the extent
  // along that axis its length L, and their area divided by L its width w,
  // given in m and in cells (w over the mean edge of the band's cells). The
  // ratio of the two principal radii tells a single band (small) from a
  // cross of two conjugate bands (near 1).
  void BiaxialTest::write_band_map()
  {
    FEValues<dim> fe_values(fe, quadrature, update_gradients | update_JxW_values);
    std::vector<SymmetricTensor<2, dim>> strains(quadrature.size());
    const FEValuesExtractors::Vector displacement(0);
    const auto plastic = card.state_index.find("eps_q_p");
    const bool have_plastic = plastic != card.state_index.end();
    std::vector<std::array<double, 8>> local;
    for (const auto &cell : dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fe_values.reinit(cell);
          fe_values[displacement].get_function_symmetric_gradients(solution, strains);
          const auto points = history.get_data(cell);
          double gamma = 0, vol = 0, eq = 0;
          for (unsigned int q = 0; q < quadrature.size(); ++q)
            {
              const auto &e = strains[q];
              gamma += std::sqrt(std::pow(e[0][0] - e[1][1], 2) + 4 * e[0][1] * e[0][1]) * fe_values.JxW(q);
              if (have_plastic)
                eq += points[q]->statev[plastic->second] * fe_values.JxW(q);
              vol += fe_values.JxW(q);
            }
          const auto box = cell->bounding_box();
          local.push_back({box.center()[0], box.center()[1], 0.5 * box.side_length(0), 0.5 * box.side_length(1),
                           gamma / vol, eq / vol, vol, double(cell->level())});
        }
    const auto all = Utilities::MPI::gather(comm, local, 0);
    if (Utilities::MPI::this_mpi_process(comm) != 0)
      return;
    CsvTable cells({"x", "y", "half_dx", "half_dy", "shear_strain", "eps_q_p", "area", "level"});
    cells.set_comment("what", "active cells at the end of shearing; shear_strain = eps_1 - eps_3 of the cell (total); "
                              "eps_q_p = cell average of the STATEV eps_q_p (0 if the model has none); band = cells "
                              "with eps_q_p (else shear_strain) >= half the largest value at 0.1 H..0.9 H");
    std::vector<std::array<double, 8>> rows;
    for (const auto &part : all)
      for (const auto &c : part)
        {
          cells.add_row(std::vector<double>(c.begin(), c.end()));
          rows.push_back(c);
        }
    const fs::path csv = fs::path(par.output_directory) / "band_cells.csv";
    cells.write(csv);

    // Band measurement.
    // The reference value is the largest one away from the platens (cell
    // centres at least 10 % of the height from top and bottom): where a band
    // meets a smooth platen it reflects and the strain peaks in a few cells,
    // which would otherwise set the threshold.
    const unsigned int value_column = have_plastic ? 5 : 4;
    double vmax = 0;
    for (const auto &c : rows)
      if (c[1] > 0.1 * par.height && c[1] < 0.9 * par.height)
        vmax = std::max(vmax, c[value_column]);
    band = BandMeasure{};
    band.n_cells = rows.size();
    if (vmax > 0)
      {
        double w_sum = 0, xm = 0, ym = 0, area = 0, edge = 0;
        unsigned int n = 0;
        for (const auto &c : rows)
          if (c[value_column] >= 0.5 * vmax)
            {
              const double w = c[value_column] * c[6];
              w_sum += w;
              xm += w * c[0];
              ym += w * c[1];
              area += c[6];
              edge += std::sqrt(c[6]);
              ++n;
            }
        xm /= w_sum;
        ym /= w_sum;
        double cxx = 0, cyy = 0, cxy = 0;
        for (const auto &c : rows)
          if (c[value_column] >= 0.5 * vmax)
            {
              const double w = c[value_column] * c[6];
              cxx += w * (c[0] - xm) * (c[0] - xm);
              cyy += w * (c[1] - ym) * (c[1] - ym);
              cxy += w * (c[0] - xm) * (c[1] - ym);
            }
        cxx /= w_sum;
        cyy /= w_sum;
        cxy /= w_sum;
        const double angle = 0.5 * std::atan2(2 * cxy, cxx - cyy); // major axis, from +x
        const double mean = 0.5 * (cxx + cyy), dev = std::sqrt(0.25 * std::pow(cxx - cyy, 2) + cxy * cxy);
        const double ux = std::cos(angle), uy = std::sin(angle);
        double smin = 1e300, smax = -1e300;
        for (const auto &c : rows)
          if (c[value_column] >= 0.5 * vmax)
            {
              const double s = (c[0] - xm) * ux + (c[1] - ym) * uy;
              smin = std::min(smin, s);
              smax = std::max(smax, s);
            }
        band.cells_in_band = n;
        band.max_value     = vmax;
        band.inclination_deg = std::abs(std::atan(std::tan(angle))) * 180 / M_PI;
        band.radius_ratio  = std::sqrt(std::max(mean - dev, 0.0) / std::max(mean + dev, 1e-300));
        band.cell_edge     = edge / n;
        band.length        = smax - smin + band.cell_edge;
        band.width         = area / band.length;
        band.width_cells   = band.width / band.cell_edge;
        band.centre_x      = xm;
        band.centre_y      = ym;
        band.measured      = true;
      }
    if (!par.write_png)
      return;
    for (const bool plastic_map : {false, true})
      {
        if (plastic_map && !have_plastic)
          continue;
        Figure fig;
        fig.width_px  = 700;
        fig.height_px = int(700 * par.height / par.width);
        std::ostringstream title;
        title << (plastic_map ? "eps_q_p" : "shear strain") << " at eps_1 = " << std::setprecision(3)
              << curve.at(curve.n_rows() - 1, "eps_1") << ", " << triangulation.n_global_active_cells() << " cells";
        if (band.measured)
          title << "; band " << std::setprecision(3) << band.inclination_deg << " deg, "
                << band.width * 1e3 << " mm = " << band.width_cells << " cells wide";
        fig.title     = title.str();
        auto &panel   = fig.panels.emplace_back();
        panel.xlabel  = "x [m]";
        panel.ylabel  = "y [m]";
        panel.commands = {"set size ratio -1", "set palette rgbformulae 33,13,10", "unset key",
                          std::string("set cblabel '") + (plastic_map ? "eps_q_p" : "shear strain") + "'"};
        panel.series.push_back({csv, "x",
                                std::string("(column('y')):(column('half_dx')):(column('half_dy')):(column('") +
                                  (plastic_map ? "eps_q_p" : "shear_strain") + "'))",
                                "", "boxxyerror", "fs solid 1.0 noborder lc palette"});
        std::string message;
        const fs::path png = fs::path(par.output_directory) / (plastic_map ? "band_plastic.png" : "band.png");
        if (!render_png(fig, png, &message))
          std::cerr << "warning: " << png.filename().string() << " not drawn: " << message << "\n";
      }
  }

  // @sect3{Summary of a run}
  //
  // One row (summary.csv) with what a mesh study compares: the peak of the
  // stress ratio and where it is, the residual ratio at the end, the
  // post-peak slope (secant from the peak to where half of the drop to the
  // end value is reached), the energies (work of the boundary tractions and
  // plastic dissipation, in total and after the peak), the mobilised
  // friction and dilatancy angles at the peak (from the boundary values) with
  // the Mohr-Coulomb (45 + phi/2), Roscoe (45 + psi/2) and Arthur
  // (45 + (phi + psi)/4) band inclinations, and the measured band.
  void BiaxialTest::write_summary()
  {
    if (Utilities::MPI::this_mpi_process(comm) != 0)
      return;
    std::vector<std::size_t> shear;
    for (std::size_t i = 0; i < curve.n_rows(); ++i)
      if (curve.at(i, "stage") == 2)
        shear.push_back(i);
    if (shear.size() < 3)
      return;
    std::size_t peak = shear.front();
    for (const auto i : shear)
      if (curve.at(i, "stress_ratio") > curve.at(peak, "stress_ratio"))
        peak = i;
    const std::size_t last = shear.back();
    const double r_peak = curve.at(peak, "stress_ratio"), r_end = curve.at(last, "stress_ratio");
    const double e_peak = curve.at(peak, "eps_1"), e_end = curve.at(last, "eps_1");
    const bool has_peak = peak != last && r_peak - r_end > 1e-3 * r_peak;
    double slope = 0, half_drop_strain = 0;
    if (has_peak)
      {
        const double target = r_peak - 0.5 * (r_peak - r_end);
        std::size_t k = peak;
        while (k < last && curve.at(k, "stress_ratio") > target)
          ++k;
        half_drop_strain = curve.at(k, "eps_1") - e_peak;
        slope = (curve.at(k, "stress_ratio") - r_peak) / std::max(half_drop_strain, 1e-300);
      }
    // The energy dissipated while the specimen softens: plastic work (and
    // work of the boundary tractions) from the peak to where 90 % of the
    // drop of the stress ratio to its end value has happened. For a local
    // softening model it falls with the element size (the band narrows);
    // after that point the band flows at nearly residual stress.
    std::size_t k90 = peak;
    if (has_peak)
      while (k90 < last && curve.at(k90, "stress_ratio") > r_peak - 0.9 * (r_peak - r_end))
        ++k90;
    // Angles at the peak: phi from the stress ratio, psi from the boundary
    // strain increments of the steps either side of the peak.
    const double phi = r_peak >= 1 ? std::asin((r_peak - 1) / (r_peak + 1)) : 0.0; // 0: no compressive peak
    const std::size_t a = peak > shear.front() ? peak - 1 : peak, b = peak < last ? peak + 1 : peak;
    const double d1 = curve.at(b, "eps_1") - curve.at(a, "eps_1"), d3 = curve.at(b, "eps_3") - curve.at(a, "eps_3");
    const double sin_psi = d1 - d3 != 0 ? -(d1 + d3) / (d1 - d3) : 0.0;
    const double psi = std::asin(std::clamp(sin_psi, -1.0, 1.0));
    const double deg = 180 / M_PI;
    std::vector<std::pair<std::string, double>> v = {
      {"cells", double(triangulation.n_global_active_cells())},
      {"dofs", double(dof_handler.n_dofs())},
      {"refinements", double(refinements_done)},
      {"shear_steps", double(shear.size() - 1)},
      {"step_cuts", double(total_cuts)},
      {"step_growths", double(step_growths)},
      {"newton_iterations", double(total_newton)},
      {"peak_stress_ratio", r_peak},
      {"eps_1_at_peak", e_peak},
      {"end_stress_ratio", r_end},
      {"eps_1_at_end", e_end},
      {"has_peak", has_peak ? 1.0 : 0.0},
      {"post_peak_secant_slope", slope},
      {"half_drop_strain", half_drop_strain},
      {"external_work", curve.at(last, "external_work")},
      {"external_work_post_peak", curve.at(last, "external_work") - curve.at(peak, "external_work")},
      {"softening_strain_90", curve.at(k90, "eps_1") - e_peak},
      {"external_work_softening_90", curve.at(k90, "external_work") - curve.at(peak, "external_work")},
      {"phi_peak_deg", phi * deg},
      {"psi_peak_deg", psi * deg},
      {"theta_mohr_coulomb_deg", 45 + 0.5 * phi * deg},
      {"theta_roscoe_deg", 45 + 0.5 * psi * deg},
      {"theta_arthur_deg", 45 + 0.25 * (phi + psi) * deg}};
    {
      // Timing of the shearing stage (last pass): medians over its steps.
      std::vector<double> step_s, iteration_s;
      double assembly = 0, solver = 0;
      for (std::size_t i = 0; i < timing.n_rows(); ++i)
        if (timing.at(i, "stage") == 2)
          {
            step_s.push_back(timing.at(i, "step_seconds"));
            if (timing.at(i, "newton_iterations") > 0)
              iteration_s.push_back(timing.at(i, "seconds_per_iteration"));
            assembly += timing.at(i, "assembly_seconds");
            solver += timing.at(i, "solver_seconds");
          }
      auto median = [](std::vector<double> x) {
        if (x.empty())
          return 0.0;
        std::sort(x.begin(), x.end());
        return x.size() % 2 ? x[x.size() / 2] : 0.5 * (x[x.size() / 2 - 1] + x[x.size() / 2]);
      };
      v.push_back({"ranks", double(Utilities::MPI::n_mpi_processes(comm))});
      v.push_back({"median_step_seconds", median(step_s)});
      v.push_back({"median_iteration_seconds", median(iteration_s)});
      v.push_back({"shear_assembly_seconds", assembly});
      v.push_back({"shear_solver_seconds", solver});
    }
    if (track_plastic_work)
      {
        v.push_back({"plastic_work", curve.at(last, "plastic_work")});
        v.push_back({"plastic_work_post_peak", curve.at(last, "plastic_work") - curve.at(peak, "plastic_work")});
        v.push_back({"plastic_work_softening_90", curve.at(k90, "plastic_work") - curve.at(peak, "plastic_work")});
      }
    if (band.measured)
      for (const auto &[name, value] :
           std::vector<std::pair<std::string, double>>{{"band_inclination_deg", band.inclination_deg},
                                                       {"band_width_m", band.width},
                                                       {"band_width_cells", band.width_cells},
                                                       {"band_cell_edge_m", band.cell_edge},
                                                       {"band_length_m", band.length},
                                                       {"band_cells", double(band.cells_in_band)},
                                                       {"band_radius_ratio", band.radius_ratio},
                                                       {"band_centre_x", band.centre_x},
                                                       {"band_centre_y", band.centre_y},
                                                       {"band_max_value", band.max_value}})
        v.push_back({name, value});
    std::vector<std::string> names;
    std::vector<double> row;
    for (auto &[name, value] : v)
      {
        // An angle of a path in tension is undefined and reported as 0 (the
        // file says so); any other value that is not finite stops the write
        // (CsvTable::write names the column).
        if (!std::isfinite(value) && name.ends_with("_deg"))
          value = 0;
        names.push_back(name);
        row.push_back(value);
      }
    CsvTable t(names);
    t.set_comment("program", std::string("microplast-fe-biaxial ") + version_string());
    t.set_comment("parameters", par.file);
    t.set_comment("what", "energies in J per m of thickness; slope in 1/strain of sigma_1/sigma_3 against eps_1; "
                          "angles from the horizontal (sigma_3 direction), 0 where undefined; band from cells with "
                          "eps_q_p >= half its largest value at 0.1 H..0.9 H");
    t.add_row(row);
    t.write(fs::path(par.output_directory) / "summary.csv");
    std::cout << "  summary:";
    for (const auto &[name, value] : v)
      std::cout << " " << name << "=" << value;
    std::cout << "\n";
  }

  void BiaxialTest::write_debug_logs() const
  {
    if (par.debug_call_log.empty() || Utilities::MPI::this_mpi_process(comm) != 0)
      return;
    const fs::path calls = fs::path(par.output_directory) / par.debug_call_log;
    fs::path newton = calls;
    newton.replace_filename(calls.stem().string() + "_newton.csv");
    fs::create_directories(calls.parent_path());
    debug_calls.write(calls);
    debug_newton.write(newton);
    pcout << "  debug: " << debug_calls.n_rows() << " UMAT calls of " << debug_attempts_done
          << " increment attempt(s) in " << calls.string() << ", Newton details in " << newton.string() << "\n";
  }

  void BiaxialTest::write_outputs()
  {
    if (debug_attempts_done < par.debug_attempts)
      write_debug_logs();
    if (Utilities::MPI::this_mpi_process(comm) != 0)
      return;
    const fs::path dir(par.output_directory);
    curve.write(dir / "curve.csv");
    newton_log.write(dir / "newton.csv");
    timing.write(dir / "timing.csv");
    if (!par.write_png)
      return;
    Figure fig;
    fig.rows = 1;
    fig.cols = 2;
    fig.width_px = 1200;
    fig.height_px = 500;
    std::string model_name = card.name;
    std::replace(model_name.begin(), model_name.end(), '_', ' '); // (gnuplot would subscript)
    fig.title = "FE biaxial test (" + par.scene + ", " + par.path + ", " + model_name + ")";
    fig.panels.resize(2); // (emplace_back twice would invalidate the first reference)
    auto &a = fig.panels[0];
    a.title = "stress ratio";
    a.xlabel = "eps_1 [%]";
    a.ylabel = "sigma_1/sigma_3";
    a.series.push_back({dir / "curve.csv", "(100*column('eps_1'))", "stress_ratio", "FE", "linespoints", "pt 7 ps 0.4"});
    auto &b = fig.panels[1];
    b.title = "volumetric strain (compression positive)";
    b.xlabel = "eps_1 [%]";
    b.ylabel = "eps_v [%]";
    b.series.push_back({dir / "curve.csv", "(100*column('eps_1'))", "(100*column('eps_v'))", "FE", "linespoints", "pt 7 ps 0.4"});
    std::string message;
    if (!render_png(fig, dir / "curve.png", &message))
      std::cerr << "warning: curve.png not drawn: " << message << "\n";
    Figure nf;
    nf.title = "Newton residual per iteration (each load step one line)";
    auto &p = nf.panels.emplace_back();
    p.xlabel = "iteration";
    p.ylabel = "|R| / (p0 W)";
    p.logy = true;
    p.series.push_back({dir / "newton.csv", "iteration", "residual", "", "linespoints", "pt 7 ps 0.5"});
    if (!render_png(nf, dir / "newton.png", &message))
      std::cerr << "warning: newton.png not drawn: " << message << "\n";
  }

  // @sect3{The run: isotropic compression, then shearing}
  void BiaxialTest::run()
  {
    const unsigned int ranks = Utilities::MPI::n_mpi_processes(comm);
    pcout << "microplast-fe-biaxial " << version_string() << ": scene " << par.scene << ", path " << par.path
          << ", " << ranks << " rank(s)\n"
          << "  UMAT " << par.umat_library << ", CMNAME " << card.name << ", " << card.props.size()
          << " PROPS (" << card.source << "), NSTATV " << card.initial_state.size() << "\n";
    check_umat_accepts_initial_state();
    make_grid();
    remove_stale_vtu();
    curve_template = curve;
    newton_template = newton_log;
    timing_template = timing;
    const bool restart = par.scene == "specimen" && par.refinement_strategy == "restart";
    bool failed = false;
    for (unsigned int pass = 0;; ++pass)
      {
        const auto pass_start = std::chrono::steady_clock::now();
        if (pass > 0)
          {
            // a fresh start of the load path on the refined mesh
            curve = curve_template;
            newton_log = newton_template;
            timing = timing_template;
            total_cuts = total_newton = kinc_counter = step_growths = 0;
            step_newton = step_cuts = 0;
            total_regularized = regularized_points = 0;
            plastic_work = external_work = 0;
            vtu_refused = 0; // (the last pass's VTU alone counts, as its curve)
            first_vtu_refusal.clear();
            have_previous_increment = false;
            previous_dt = 0;
          }
        failed = run_load_path();
        passes.add_row({double(pass), double(triangulation.n_global_active_cells()), double(dof_handler.n_dofs()),
                        double(curve.n_rows() - 1 - par.isotropic_steps), double(total_newton), double(total_cuts),
                        std::chrono::duration<double>(std::chrono::steady_clock::now() - pass_start).count()});
        pcout << "  pass " << pass << ": " << triangulation.n_global_active_cells() << " cells, " << dof_handler.n_dofs()
              << " dofs, " << total_newton << " Newton iterations, " << total_cuts << " step cuts"
              << (failed ? ", stopped before the end" : "") << "\n";
        if (!restart || pass >= par.refinement_cycles)
          break;
        refine_for_restart();
      }
    if (par.scene == "specimen")
      {
        write_vtu(final_vtu_step);
        write_band_map();
      }
    // the last collective before the files that rank 0 alone writes: a refusal there (a
    // non-finite value, CsvTable::write) throws on rank 0 only, and no rank may then wait in a
    // collective call for it
    const auto fallbacks_all_ranks = perturbation_active ? Utilities::MPI::sum(perturbation_fallbacks, comm) : 0;
    write_outputs();
    if (restart && Utilities::MPI::this_mpi_process(comm) == 0)
      passes.write(fs::path(par.output_directory) / "passes.csv");
    write_summary();
    pcout << "  done: " << curve.n_rows() << " rows, " << total_newton << " Newton iterations, " << total_cuts
          << " step cuts, " << step_growths << " step growths, " << refinements_done << (restart ? " restarts on refined meshes, " : " refinements, ")
          << total_regularized << " regularized tangents, "
          << (par.line_search_steps > 0 ? std::to_string(line_search_backtracks) + " line-search halvings, " : std::string())
          << (perturbation_active
                ? "perturbation tangent (" + std::to_string(fallbacks_all_ranks) +
                    " point evaluations kept the UMAT's DDSDDE), "
                : std::string())
          << dof_handler.n_dofs() << " dofs; wrote "
          << par.output_directory << "/{curve,newton,timing}.csv\n";
    if (failed || vtu_refused > 0)
      throw std::runtime_error(
        std::string(failed ? "shearing stopped before the end (see the log)" : "") + (failed && vtu_refused ? "; " : "") +
        (vtu_refused ? std::to_string(vtu_refused) + " VTU output(s) not written, the first at " + first_vtu_refusal
                     : std::string()));
  }

  // One pass of the load path on the current mesh: isotropic compression,
  // then shearing. Returns true if shearing stopped before the end.
  bool BiaxialTest::run_load_path()
  {
    const unsigned int ranks = Utilities::MPI::n_mpi_processes(comm);
    stage = Stage::isotropic;
    perturbation_active = par.tangent == "perturbation" && par.perturbation_from <= 0;
    setup_system();
    initialize_history(true);
    solution = 0;
    solution_old = 0;
    solution_previous_step = 0;
    time = 0;
    top_traction = lateral_traction = lateral_traction_old = lateral_traction_previous = par.initial_pressure;
    record_row(0);

    auto wall = [] { return std::chrono::steady_clock::now(); };
    const auto run_start = wall();
    const unsigned int n_total = par.isotropic_steps + par.shear_steps;
    auto finish_step = [&](unsigned int step, std::chrono::steady_clock::time_point start) {
      const double seconds = std::chrono::duration<double>(wall() - start).count();
      record_row(step);
      timing.add_row({double(step), time, double(static_cast<int>(stage)), double(ranks), double(dof_handler.n_dofs()),
                      seconds, double(step_newton), step_newton ? seconds / step_newton : 0.0, assembly_seconds,
                      solver_seconds});
      total_newton += step_newton;
      const double elapsed = std::chrono::duration<double>(wall() - run_start).count();
      if (step % std::max(1u, n_total / 20) == 0 || step == n_total)
        pcout << "  step " << step << "/" << n_total << " t = " << time << ": " << step_newton
              << " Newton iterations, " << step_cuts << " cuts, sigma_1/sigma_3 = " << curve.row(curve.n_rows() - 1)[8]
              << "; " << std::fixed << std::setprecision(2) << elapsed / step << " s/step, ETA "
              << elapsed / step * (n_total - step) << " s" << std::defaultfloat << std::setprecision(6) << "\n";
      const auto regularized = Utilities::MPI::sum(regularized_points, comm);
      if (regularized > 0)
        pcout << "  step " << step << ": " << regularized
              << " point evaluations had a tangent without deviatoric stiffness (regularized in K only)\n";
      total_regularized += regularized;
      regularized_points = 0;
      step_newton = step_cuts = 0;
      assembly_seconds = solver_seconds = 0;
    };

    // Stage 1: isotropic compression by tractions, p from the initial pressure to p0.
    stage = Stage::isotropic;
    for (unsigned int k = 1; k <= par.isotropic_steps; ++k)
      {
        const auto start = wall();
        const double p = par.initial_pressure + (par.confining_pressure - par.initial_pressure) * k / par.isotropic_steps;
        if (!advance(double(k) / par.isotropic_steps, p, p, 0.0, k))
          throw std::runtime_error("stage 1 failed at step " + std::to_string(k) + " (see the log above)");
        finish_step(k, start);
      }

    // Stage 2: the top becomes displacement-controlled.
    stage = Stage::shearing;
    {
      // Same mesh and dofs; only the constraints change. Keep the solution.
      TrilinosWrappers::MPI::Vector u(owned_dofs, comm);
      u = solution_old;
      setup_system();
      solution = solution_old = solution_previous_step = u;
    }
    have_previous_increment = false;
    shear_start_strain = curve.at(curve.n_rows() - 1, "eps_1");
    // Shear step k ends at the pseudo-time 1 + (axial strain so far)/(Axial strain). With
    // Loading/First shear increment above the nominal step, step 1 takes that strain
    // and the other steps share the rest equally.
    const double nominal = par.axial_strain / par.shear_steps;
    const double first   = par.shear_steps > 1 ? std::max(nominal, par.first_shear_increment) : nominal;
    const bool   uneven  = first > nominal; // (N >= 2 then)
    auto shear_fraction_at = [&](unsigned int k) { // of Axial strain, at the end of shear step k
      if (!uneven)
        return double(k) / par.shear_steps; // the equal steps, exactly as before the option
      return k == 0 ? 0.0 : k == par.shear_steps ? 1.0
                                                 : (first + (par.axial_strain - first) * double(k - 1) /
                                                              double(par.shear_steps - 1)) / par.axial_strain;
    };
    if (uneven)
      pcout << "  first shear step: axial strain " << first << " (Loading/First shear increment; nominal " << nominal
            << "), then " << par.shear_steps - 1 << " steps of " << (par.axial_strain - first) / (par.shear_steps - 1) << "\n";
    // With the UMAT's step error control, the first First shear increment of axial strain is one
    // increment without it (PROPS(P+7) passed as 0), the rest of the path with it. Every point
    // starts that increment at the tip of the surface, where the one-step error hardly falls with
    // the step: the control would cut it below the floor, to where the global Newton stalls on the
    // points that flip between the elastic and the plastic branch (docs/accuracy.md, "Finite
    // element", sessions 29-30). Its own failures (PNEWDT < 1 for any other reason, Newton) still cut it.
    const double held = card.step_error_control() && par.first_shear_increment > 0
                          ? std::min(par.first_shear_increment, shear_fraction_at(1) * par.axial_strain)
                          : 0.0;
    if (held == 0 && card.step_error_control() && par.scene == "specimen")
      pcout << "  note: the step error control applies from the tip of the surface (Loading/First shear increment = 0); "
               "if the first shear step stops, set it (e.g. 5e-4, docs/fe_demo.md)\n";
    if (held > 0 && held < par.axial_strain)
      pcout << "  first shear increment: axial strain " << held
            << " without the step error control (Loading/First shear increment), then with PROPS("
            << card.step_error_entry + 1 << ") = " << card.props[card.step_error_entry] << "\n";
    else if (held > 0)
      pcout << "  note: Loading/First shear increment covers the whole shearing stage (one shear step): the "
               "step error control does not act in it\n";
    bool failed = false;
    const bool during = par.refinement_strategy == "during shearing";
    for (unsigned int k = 1; k <= par.shear_steps; ++k)
      {
        const auto start = wall();
        const double top_step =
          uneven ? (shear_fraction_at(k) - shear_fraction_at(k - 1)) * par.axial_strain * par.height
                 : par.axial_strain / par.shear_steps * par.height;
        bool done = true;
        if (k == 1 && held > 0)
          {
            // the held piece, then (if the first step is longer) the rest of step 1 under the control;
            // both pieces cut relative to the whole step 1 (Loading/Minimum increment)
            const double first_strain = shear_fraction_at(1) * par.axial_strain, part = held / first_strain;
            const double span = shear_fraction_at(1);
            {
              struct Hold // (reset also if advance() throws)
              {
                bool &flag;
                ~Hold() { flag = false; }
              } hold{step_error_held};
              step_error_held = true;
              done = advance(part < 1 ? 1.0 + held / par.axial_strain : 1.0 + shear_fraction_at(1), 0.0,
                             par.confining_pressure, top_step * part, par.isotropic_steps + k, span);
            }
            if (done && part < 1)
              done = advance(1.0 + shear_fraction_at(1), 0.0, par.confining_pressure, top_step * (1 - part),
                             par.isotropic_steps + k, span);
          }
        else
          done = advance(1.0 + shear_fraction_at(k), 0.0, par.confining_pressure, top_step, par.isotropic_steps + k);
        if (!done)
          {
            pcout << "  stopping shearing at step " << k << ": the increment could not be completed\n";
            failed = true;
            break;
          }
        finish_step(par.isotropic_steps + k, start);
        const double eps_shear = curve.at(curve.n_rows() - 1, "eps_1") - shear_start_strain;
        if (par.scene == "specimen" && par.vtu_every > 0 && k % par.vtu_every == 0)
          write_vtu(par.isotropic_steps + k);
        if (par.scene == "specimen" && during && refinements_done < par.refinement_cycles && eps_shear >= par.refine_from_strain &&
            (k % par.refine_every == 0) && k < par.shear_steps)
          refine_mesh();
      }
    return failed;
  }

  // @sect3{PROPS from the parameter file or the calibration file}
  MaterialCard make_material_card(const Parameters &par, const UmatLibrary &lib)
  {
    MaterialCard card;
    card.name = par.model;
    if (!par.properties.empty())
      {
        if (par.step_error_tolerance > 0)
          throw InputError(par.source_of("Material/Step error tolerance"), "Material/Step error tolerance",
                           "is set with explicit Material/Properties: append it to the Properties as their "
                           "PROPS(P+7) instead (or leave Properties empty)");
        card.props         = par.properties;
        card.initial_state = par.initial_state;
        card.initial_state.resize(par.n_state_variables, 0.0);
        card.source        = "parameter file";
        using NpropsOf        = int (*)(const char *);
        const auto nprops_of  = reinterpret_cast<NpropsOf>(lib.symbol("microplast_umat_nprops"));
        const int  standard   = nprops_of != nullptr ? nprops_of(par.model.c_str()) : -1;
        if (standard > 0 && card.props.size() == std::size_t(standard) + 1)
          card.set_step_error_entry(standard);
        for (const auto &[name, index] : par.state_names)
          {
            if (index >= int(card.initial_state.size()))
              throw InputError(par.source_of("Material/State variable names"), "Material/State variable names",
                               name + ":" + std::to_string(index + 1) + " exceeds Material/State variables = " +
                                 std::to_string(card.initial_state.size()));
            card.state_index[name] = index;
          }
        return card;
      }
    // The library's C helpers (material/umat/include/microplast/umat.h):
    // PROPS from a calibration file, NSTATV and the names of the STATEV.
    using PropsFromFile = int (*)(const char *, const char *, double *, int, int *, char *, int);
    using NstatvOf      = int (*)(const char *);
    using StatevName    = int (*)(const char *, int, char *, int);
    const auto props_from_file = reinterpret_cast<PropsFromFile>(lib.symbol("microplast_umat_props_from_file"));
    const auto nstatv_of       = reinterpret_cast<NstatvOf>(lib.symbol("microplast_umat_nstatv"));
    const auto statev_name     = reinterpret_cast<StatevName>(lib.symbol("microplast_umat_statev_name"));
    if (props_from_file == nullptr || nstatv_of == nullptr)
      throw InputError(par.source_of("Material/Properties"), "Material/Properties",
                       "is empty and the UMAT library has no microplast_umat_props_from_file / "
                       "microplast_umat_nstatv helper: give PROPS and State variables explicitly");
    // The model name first: an unknown one would otherwise surface as an error of the
    // calibration file, which is not where the mistake is.
    const int nstatv = nstatv_of(par.model.c_str());
    if (nstatv < 0)
      throw InputError(par.source_of("Material/Model"), "Material/Model",
                       "'" + par.model + "' is not a model of " + par.umat_library +
                         " (microstructural, modified_cam_clay, original_cam_clay, linear_elastic, or the "
                         "aliases of docs/umat.md)");
    std::string calibration = par.calibration_file;
    if (calibration.empty())
      {
        const fs::path root = fs::path(MICROPLAST_FE_SOURCE_DIR).parent_path();
        calibration = (root / "calibration/data/default_calibration.json").string();
        if (!fs::exists(calibration))
          calibration = (root / "material/data/paper_calibration.json").string();
      }
    // A relative path that does not exist from the working directory is
    // taken relative to the parameter file (so fe_demo/shear_band.prm can
    // name its material file beside it) when the file gave it; one given
    // with --set is the command line's, relative to the working directory
    // only (until session 35 it too was tried beside the .prm file).
    const bool calibration_from_file = !par.set_on_command_line.count("Material/Calibration file");
    if (calibration_from_file && !fs::exists(calibration) && fs::path(calibration).is_relative() &&
        fs::exists(fs::path(par.file).parent_path() / calibration))
      calibration = (fs::path(par.file).parent_path() / calibration).string();
    if (!fs::exists(calibration))
      throw InputError(par.source_of("Material/Calibration file"), "Material/Calibration file", "'" + calibration + "' does not exist");
    std::vector<double> props(512);
    int nprops = 0;
    char message[1024] = {0};
    if (props_from_file(calibration.c_str(), par.model.c_str(), props.data(), int(props.size()), &nprops, message,
                        int(sizeof message)) != 0)
      throw InputError(par.source_of("Material/Calibration file"), "Material/Calibration file", calibration + ": " + message);
    props.resize(nprops);
    if (par.ocr_at_p0 > 0)
      {
        // umat.h: PROPS(P+5) of P+6 is the initial overconsolidation ratio p_x/p.
        if (nprops < 6)
          throw InputError(par.source_of("Material/Overconsolidation ratio at p0"), "Material/Overconsolidation ratio at p0",
                           "the library's PROPS have no overconsolidation entry");
        if (par.ocr_at_p0 < 1)
          throw InputError(par.source_of("Material/Overconsolidation ratio at p0"), "Material/Overconsolidation ratio at p0", "must be >= 1 (or 0: file's value)");
        props[nprops - 2] = par.ocr_at_p0 * par.confining_pressure / par.initial_pressure;
      }
    // The optional seventh entry after the standard P + 6 (umat.h): the UMAT's step error control,
    // for the implicit integrator only (PROPS(P+1) = 0; the library refuses it otherwise, at every call).
    if (par.step_error_tolerance > 0)
      {
        if (nprops < 6 || props[nprops - 6] != 0.0)
          throw InputError(par.source_of("Material/Step error tolerance"), "Material/Step error tolerance",
                           "applies to the implicit integrator only, and " + calibration +
                             " selects integrator " + (nprops < 6 ? std::string("?") : format_exact(props[nprops - 6])) +
                             " (PROPS(P+1)): set its integration.integrator to implicit, or leave this 0");
        props.push_back(par.step_error_tolerance);
      }
    card.props = props;
    if (par.step_error_tolerance > 0)
      card.set_step_error_entry(int(props.size()) - 1);
    // STATEV all zero: the library builds its state from STRESS on the first call.
    card.initial_state.assign(nstatv, 0.0);
    card.source = calibration;
    if (statev_name != nullptr)
      for (int i = 0; i < nstatv; ++i)
        {
          char name[128] = {0};
          if (statev_name(par.model.c_str(), i, name, int(sizeof name)) == 0 && name[0] != 0)
            card.state_index[name] = i;
        }
    for (const auto &[name, index] : par.state_names)
      if (index < nstatv)
        card.state_index[name] = index;
    return card;
  }
  // @sect3{The comparison chart}
  //
  //   microplast-fe-biaxial chart --out DIR --fe LABEL=curve.csv ... [--dem LABEL=series.csv ...]
  //                               [--dem-manifest manifest.json] [--dem-dir DIR] [--p 50e3]
  //                               [--dem-window 0.01] [--ratio-max 3]
  //
  // sigma_1/sigma_3 and eps_v against eps_1 during shearing, for FE runs and
  // DEM time series (docs/csv_schema.md): each --dem file, which must be a
  // shearing test at --p (else an input error naming it), and every time
  // series found under --dem-dir (searched recursively; files that are not a
  // shearing test at --p are skipped and listed) whose mean stress p during
  // shearing is within 20 % of --p. --dem-manifest reads a calibration
  // manifest (docs/calibration.md; series relative to its folder) and draws
  // those of its "shear" runs that are at --p, labelled "DEM <folder>
  // (calibration)"; a listed series that is missing is an input error naming
  // the manifest and the entry. ./run.sh passes the embedded calibration's
  // manifest, so that the chart compares the models with their own DEM data;
  // --dem-dir draws a whole archive of runs.
  // A DEM file with a `stage` column is cut to its last stage (the shearing);
  // strains are counted from the start of shearing (first shearing row of a
  // DEM file, first stage-2 row of an FE curve). The DEM wall stresses of a
  // small specimen fluctuate (+-15 %). Files written since commit 4cc6a97
  // carry time averages over each row's interval in sigma_1, sigma_3 and the
  // instantaneous values in sigma_1_inst, sigma_3_inst (docs/csv_schema.md);
  // older files have instantaneous sigma_1, sigma_3 only. A row interval is
  // far shorter than the fluctuations (the 5651-disk row averages still
  // scatter by +-30 %), so in both cases the chart draws the instantaneous
  // ratio as grey points and a centred running mean of sigma_1 and sigma_3
  // over a window of --dem-window in eps_1 (ratio of the means; 0: none). The chart's data are written
  // as one CSV per curve beside the PNG, and the log lists the files used.
  // No file, no curve.
  namespace
  {
    std::string file_label(const std::string &label)
    {
      std::string file = label;
      for (char &ch : file)
        if (!std::isalnum(static_cast<unsigned char>(ch)))
          ch = '_';
      return file;
    }

    // The chart subcommands take "--option value" pairs; both read values
    // and LABEL=path curve arguments through these two, so their messages
    // agree.
    std::string option_value(const std::vector<std::string> &args, std::size_t &i)
    {
      if (i + 1 >= args.size())
        throw InputError("command line", args[i], "needs a value");
      return args[++i];
    }

    // The chart subcommands write into a staging folder inside DIR (support/staging.hpp, as
    // `microplast-calibrate run`) and move its files into DIR only when every one is written, so that a
    // refusal (the second --fe file missing, a --run without a column) leaves DIR as it was and a DIR this run
    // made is removed again. (until session 39 the first curves' CSVs were in DIR before the next input was
    // read, and `--out FILE` ended in a filesystem error, exit 1) The figure's kept gnuplot script names its
    // data relative to its own folder (plot.cpp), so it draws in DIR as it did in the staging folder.
    const fs::path &chart_folder(const fs::path &out)
    {
      // (a file in the way, or above the folder: until session 40 only the first was refused)
      const std::string problem = output_folder_problem(out.string());
      if (!problem.empty())
        throw InputError("command line", "--out", problem);
      return out;
    }

    // A number option's value, read whole. (until session 39 deal.II's Utilities::string_to_double, whose
    // exception main() reported with exit 1 and a multi-line text that named no option: `--p ''`, `--p 5e`)
    double number_value(const std::vector<std::string> &args, std::size_t &i)
    {
      const std::string option = args[i], value = option_value(args, i);
      char *end = nullptr;
      const double x = std::strtod(value.c_str(), &end);
      if (value.empty() || end != value.c_str() + value.size() || !std::isfinite(x))
        throw InputError("command line", option, "'" + value + "' is not a finite number");
      return x;
    }

    std::pair<std::string, fs::path> labelled_path(const std::string &option,
                                                   const std::string &value,
                                                   const std::string &example)
    {
      const auto eq = value.find('=');
      if (eq == std::string::npos || eq == 0)
        throw InputError("command line", option, "expected LABEL=" + example + ", got '" + value + "'");
      return {value.substr(0, eq), value.substr(eq + 1)};
    }
  } // namespace

  // What a chart CSV records as its source: the path relative to the
  // repository when the file lies inside it, else only the file's directory
  // and name (a run directory under /tmp means nothing on another machine).
  std::string source_label(const fs::path &file)
  {
    const fs::path root = fs::weakly_canonical(fs::path(MICROPLAST_FE_SOURCE_DIR).parent_path());
    const fs::path f    = fs::weakly_canonical(fs::absolute(file));
    const fs::path rel  = f.lexically_relative(root);
    if (!rel.empty() && *rel.begin() != "..")
      return rel.generic_string();
    return (f.parent_path().filename() / f.filename()).generic_string() + " (outside the repository)";
  }

  int run_chart(const std::vector<std::string> &args)
  {
    fs::path out = "chart";
    fs::path dem_dir, dem_manifest;
    double p_target = 50e3, window = 0.01, ratio_max = 3;
    std::vector<std::pair<std::string, fs::path>> fe_runs, dem_runs;
    for (std::size_t i = 0; i < args.size(); ++i)
      {
        if (args[i] == "--out")
          out = option_value(args, i);
        else if (args[i] == "--dem-dir")
          dem_dir = option_value(args, i);
        else if (args[i] == "--dem-manifest")
          dem_manifest = option_value(args, i);
        else if (args[i] == "--p")
          p_target = number_value(args, i);
        else if (args[i] == "--dem-window")
          {
            window = number_value(args, i);
            if (!(window >= 0 && window < 0.2))
              throw InputError("command line", "--dem-window", "must be in [0, 0.2) (eps_1)");
          }
        else if (args[i] == "--ratio-max")
          {
            ratio_max = number_value(args, i);
            if (!(ratio_max > 1 && ratio_max <= 100))
              throw InputError("command line", "--ratio-max", "must be in (1, 100] (top of the stress-ratio axis)");
          }
        else if (args[i] == "--fe")
          fe_runs.push_back(labelled_path("--fe", option_value(args, i), "curve.csv"));
        else if (args[i] == "--dem")
          dem_runs.push_back(labelled_path("--dem", option_value(args, i), "series.timeseries.csv"));
        else
          throw InputError("command line", args[i],
                           "unknown chart option (--out, --fe, --dem, --dem-manifest, --dem-dir, --p, --dem-window, --ratio-max)");
      }
    if (!(p_target > 0))
      throw InputError("command line", "--p", "must be > 0 Pa");
    StagingFolder staged(chart_folder(out), ".chart-partial-");
    const fs::path &stage = staged.dir();
    struct Curve
    {
      std::string label;
      fs::path    csv;
      bool        dem;
    };
    std::vector<Curve> curves;
    auto write_fe_curve = [&](const std::string &label, const CsvTable &t, std::size_t first, const std::string &source) {
      CsvTable c({"eps_1", "stress_ratio", "eps_v"});
      c.set_comment("source", source_label(source));
      c.set_comment("what", "strains from the start of shearing; compression positive");
      const double e1 = t.at(first, "eps_1"), ev = t.at(first, "eps_v");
      for (std::size_t i = first; i < t.n_rows(); ++i)
        c.add_row({t.at(i, "eps_1") - e1, t.at(i, "stress_ratio"), t.at(i, "eps_v") - ev});
      const fs::path path = stage / ("chart_" + file_label(label) + ".csv");
      c.write(path);
      curves.push_back({label, path, false});
      std::cout << "  curve '" << label << "': " << source << " (" << c.n_rows() << " points)\n";
    };
    std::cout << "chart at p = " << p_target << " Pa:\n";
    unsigned int dem_curves = 0;
    // One DEM series: cut to its shearing stage, running mean, one chart CSV.
    // Returns why it is not drawn (empty: drawn); a CSV that is no time series
    // at all (a fit table, a snapshot) says so with not_series first, and the
    // directory scan passes over it without a line. label empty: "DEM <folder>".
    const std::string not_series = "not a time series";
    auto add_dem_curve = [&](const fs::path &f, std::string label) -> std::string {
      {
        // Only time series: the header must have the core columns.
        std::ifstream in(f);
        if (!in)
          return "cannot be read";
        std::string line;
        while (std::getline(in, line) && !line.empty() && line[0] == '#')
          ;
        if (line.find("eps_1") == std::string::npos || line.find("stress_ratio") == std::string::npos ||
            line.find("eps_v") == std::string::npos)
          return not_series + " (no eps_1, stress_ratio, eps_v columns)";
      }
      CsvTable t;
      try
        {
          t = CsvTable::read(f);
        }
      catch (const std::exception &e)
        {
          return e.what();
        }
      if (!t.has_column("p") || !t.has_column("sigma_1") || !t.has_column("sigma_3") || t.n_rows() < 3)
        return "not a time series with sigma_1, sigma_3, p";
      // The shearing: the rows of the last stage.
      std::size_t first = 0;
      if (t.has_column("stage"))
        {
          const double last_stage = t.at(t.n_rows() - 1, "stage");
          first = t.n_rows() - 1;
          while (first > 0 && t.at(first - 1, "stage") == last_stage)
            --first;
        }
      if (t.n_rows() - first < 3)
        return "fewer than 3 rows in its last stage (no shearing stage)";
      std::vector<double> p;
      double ratio_peak = 0;
      for (std::size_t i = first; i < t.n_rows(); ++i)
        {
          p.push_back(t.at(i, "p"));
          ratio_peak = std::max(ratio_peak, t.at(i, "stress_ratio"));
        }
      std::sort(p.begin(), p.end());
      const double p_median = p[p.size() / 2];
      if (std::abs(p_median - p_target) > 0.2 * p_target || ratio_peak < 1.05)
        {
          std::ostringstream why;
          why << "median p = " << p_median << " Pa, max sigma_1/sigma_3 = " << ratio_peak << " (not a shearing test at p)";
          return why.str();
        }
      const bool averaged = t.has_column("sigma_1_inst") && t.has_column("sigma_3_inst");
      const std::string s1_raw = averaged ? "sigma_1_inst" : "sigma_1", s3_raw = averaged ? "sigma_3_inst" : "sigma_3";
      CsvTable c({"eps_1", "stress_ratio", "eps_v", "stress_ratio_raw"});
      c.set_comment("source", source_label(f));
      std::ostringstream what;
      what << "shearing stage only, strains from its start; compression positive; stress_ratio = ";
      what << "running mean of sigma_1 over the running mean of sigma_3, centred window " << window
           << " in eps_1 (shortened near the ends, rows within a quarter window of an end dropped), of the "
           << (averaged ? "row-averaged wall stresses sigma_1, sigma_3" : "instantaneous wall stresses")
           << "; stress_ratio_raw = " << (averaged ? "sigma_1_inst/sigma_3_inst" : "sigma_1/sigma_3")
           << " (instantaneous)";
      c.set_comment("what", what.str());
      const double e1 = t.at(first, "eps_1"), ev = t.at(first, "eps_v");
      for (std::size_t i = first; i < t.n_rows(); ++i)
        {
          double ratio = t.at(i, "sigma_1") / t.at(i, "sigma_3");
          if (window > 0)
            {
              double a = 0, b = 0;
              const double x = t.at(i, "eps_1"), h = std::min({0.5 * window, x - e1, t.at(t.n_rows() - 1, "eps_1") - x});
              for (std::size_t j = first; j < t.n_rows(); ++j)
                if (std::abs(t.at(j, "eps_1") - x) <= h)
                  {
                    a += t.at(j, "sigma_1");
                    b += t.at(j, "sigma_3");
                  }
              ratio = a / b;
              // too close to an end for a mean: the window would be
              // shortened below half its width (the last points would
              // just repeat the instantaneous ratio)
              if (h < 0.25 * window)
                continue;
            }
          const double raw = t.at(i, s3_raw) > 0 ? t.at(i, s1_raw) / t.at(i, s3_raw) : t.at(i, "stress_ratio");
          if (!std::isfinite(ratio) || !std::isfinite(raw))
            continue;
          c.add_row({t.at(i, "eps_1") - e1, ratio, t.at(i, "eps_v") - ev, raw});
        }
      if (label.empty())
        label = "DEM " + f.parent_path().filename().string();
      std::replace(label.begin(), label.end(), '_', ' '); // (gnuplot would subscript)
      const fs::path path = stage / ("chart_" + file_label(label) + ".csv");
      c.write(path);
      curves.push_back({label, path, true});
      ++dem_curves;
      std::cout << "  curve '" << label << "': " << f.string() << " (" << c.n_rows() << " points, median p " << p_median
                << " Pa, " << (averaged ? "row-averaged wall stresses" : "instantaneous wall stresses")
                << ", running mean, window " << window << ")\n";
      return {};
    };
    // Named series first (the calibration's own): each must be drawn.
    for (const auto &[label, file] : dem_runs)
      if (const std::string why = add_dem_curve(file, label); !why.empty())
        throw InputError(file.string(), "--dem", why);
    // The shearing runs of a calibration manifest: those at --p are drawn
    // (a manifest holds the runs at every p of the calibration).
    if (!dem_manifest.empty())
      {
        for (const auto &[field, series] : microplast::fe::manifest_shear_series(dem_manifest))
          {
            const std::string label = "DEM " + series.parent_path().filename().string() + " (calibration)";
            if (const std::string why = add_dem_curve(series, label); !why.empty())
              std::cout << "  manifest run not drawn (" << field << "): " << series.string() << ": " << why << "\n";
          }
      }
    if (!dem_dir.empty() && fs::is_directory(dem_dir))
      {
        std::vector<fs::path> files;
        for (const auto &f : fs::recursive_directory_iterator(dem_dir))
          if (f.is_regular_file() && f.path().extension() == ".csv")
            files.push_back(f.path());
        std::sort(files.begin(), files.end());
        for (const auto &f : files)
          if (const std::string why = add_dem_curve(f, ""); !why.empty() && why.find(not_series) != 0)
            std::cout << "  skipped " << f.string() << ": " << why << "\n";
      }
    if (dem_curves == 0)
      std::cout << "  no DEM time series at this p (none from --dem or --dem-manifest, and none in "
                << (dem_dir.empty() ? std::string("--dem-dir: none given") : dem_dir.string()) << "): the chart has no DEM curve\n";
    for (const auto &[label, file] : fe_runs)
      {
        const CsvTable t = CsvTable::read(file);
        std::size_t first = 0;
        if (t.has_column("stage"))
          while (first + 1 < t.n_rows() && t.at(first + 1, "stage") < 2)
            ++first;
        write_fe_curve(label, t, first, file.string());
      }
    if (curves.size() == 0)
      throw InputError("command line", "--fe", "no curve to draw");
    Figure fig;
    fig.rows = 1;
    fig.cols = 2;
    fig.width_px = 1300;
    fig.height_px = 520;
    fig.title = "plane-strain biaxial shearing at p = " + std::to_string(int(std::round(p_target / 1e3))) + " kPa";
    fig.panels.resize(2); // (emplace_back twice would invalidate the first reference)
    auto &a = fig.panels[0];
    a.title = "stress ratio";
    a.xlabel = "eps_1 from start of shearing [%]";
    a.ylabel = "sigma_1/sigma_3";
    // Keys in the corners the curves leave free (top right: above the DEM
    // means and the FE plateaus, only scattered instantaneous points; bottom
    // right, below the FE plateaus, with a quarter of the panel added under
    // the lowest curve for it - bottom left covered the end of the DEM's
    // dilation), small font: up to 8 DEM series.
    // The instantaneous ratios of a DEM series reach 5-7 at single rows;
    // the axis stops at --ratio-max (3) so that the means and the models,
    // between 1 and 2.2, fill the panel (the key says the cloud is cut).
    std::ostringstream ratio_top;
    ratio_top << ratio_max;
    a.commands = {"set key top right font ',9' spacing 0.9 samplen 2", "set yrange [0:" + ratio_top.str() + "]"};
    auto &b = fig.panels[1];
    b.title = "volumetric strain (compression positive)";
    b.xlabel = "eps_1 from start of shearing [%]";
    b.ylabel = "eps_v [%]";
    b.commands = {"set offsets 0, 0, 0, graph 0.25", "set key bottom right font ',9' spacing 0.9 samplen 2"};
    // One colour per curve, the same in both panels.
    const std::vector<std::string> colours = {"#0072b2", "#e69f00", "#009e73", "#cc79a7", "#d55e00", "#56b4e9"};
    // DEM: dark, distinct shades, eight before one repeats (session 10: the
    // archive under calibration/data/dem/ holds seven 50 kPa series); the first
    // five (the calibration's five seeds since session 16) stay apart from the
    // models' colours and from the grey of the instantaneous points (session 17:
    // the second was a grey close to theirs).
    const std::vector<std::string> dem_colours = {"#000000", "#1b7837", "#aa3333", "#6a3d9a",
                                                  "#8c510a", "#2c4a8a", "#8a6d00", "#777777"};
    std::size_t next_colour = 0, next_dem = 0;
    for (const auto &c : curves)
      {
        const std::string colour =
          c.dem ? dem_colours[next_dem++ % dem_colours.size()] : colours[next_colour++ % colours.size()];
        if (c.dem)  // the instantaneous clouds share one key entry
          a.series.push_back({c.csv, "(100*column('eps_1'))", "stress_ratio_raw",
                              next_dem == 1 ? "DEM, instantaneous ratio (every series; axis cut at " + ratio_top.str() + ")"
                                            : std::string(),
                              "points", "pt 7 ps 0.3 lc rgb '#bbbbbb'"});
        a.series.push_back({c.csv, "(100*column('eps_1'))", "stress_ratio", c.dem ? c.label + " (mean)" : c.label,
                            "lines", "lw 2 lc rgb '" + colour + "'"});
        b.series.push_back({c.csv, "(100*column('eps_1'))", "(100*column('eps_v'))", c.label, "lines",
                            "lw 2 lc rgb '" + colour + "'"});
      }
    std::string message;
    const bool drawn = render_png(fig, stage / "chart.png", &message);
    staged.commit();
    if (!drawn)
      std::cerr << "warning: chart.png not drawn: " << message << "\n";
    else
      std::cout << "wrote " << (out / "chart.png").string() << "\n";
    return 0;
  }

  // @sect3{The Newton convergence figure}
  //
  //   microplast-fe-biaxial newton-chart --out DIR --run LABEL=newton.csv ... [--steps 6]
  //
  // For each run, a few shearing increments with at least three iterations
  // (evenly spread over the run), one line per increment of |R|/(p0 W)
  // against the iteration, log scale; and newton_rates.csv with every ratio
  // r_{k+1}/r_k^2 of those increments (bounded = quadratic rate) and
  // r_{k+1}/r_k.
  int run_newton_chart(const std::vector<std::string> &args)
  {
    fs::path out = "newton";
    unsigned int n_steps = 6;
    std::vector<std::pair<std::string, fs::path>> runs;
    for (std::size_t i = 0; i < args.size(); ++i)
      {
        if (args[i] == "--out")
          out = option_value(args, i);
        else if (args[i] == "--steps")
          {
            const double n = number_value(args, i);
            if (!(n >= 1 && n <= 20 && n == std::floor(n)))
              throw InputError("command line", "--steps", "must be an integer in [1, 20]");
            n_steps = unsigned(n);
          }
        else if (args[i] == "--run")
          runs.push_back(labelled_path("--run", option_value(args, i), "newton.csv"));
        else
          throw InputError("command line", args[i], "unknown newton-chart option (--out, --run, --steps)");
      }
    if (runs.empty())
      throw InputError("command line", "--run", "no run given");
    StagingFolder staged(chart_folder(out), ".chart-partial-");
    const fs::path &stage = staged.dir();
    Figure fig;
    fig.rows = 1;
    fig.cols = int(runs.size());
    fig.width_px = 600 * int(runs.size());
    fig.height_px = 500;
    fig.title = "global Newton: out-of-balance |R|/(p0 W) per iteration, one line per load increment";
    fig.panels.resize(runs.size());
    CsvTable rates({"run", "increment", "step", "iteration", "residual", "ratio_to_previous", "ratio_to_previous_squared"});
    rates.set_comment("run", "index of the --run argument, from 0");
    for (std::size_t r = 0; r < runs.size(); ++r)
      {
        const auto &[label, file] = runs[r];
        const CsvTable t = CsvTable::read(file);
        // increments: consecutive rows of one (step, t), iteration counting from 0
        std::vector<std::pair<std::size_t, std::size_t>> increments; // [begin, end)
        for (std::size_t i = 0; i < t.n_rows(); ++i)
          if (t.at(i, "iteration") == 0)
            increments.push_back({i, i + 1});
          else if (!increments.empty())
            increments.back().second = i + 1;
        std::vector<std::size_t> candidates;
        for (std::size_t k = 0; k < increments.size(); ++k)
          {
            const auto [b, e] = increments[k];
            if (t.at(b, "stage") == 2 && e - b >= 3 && t.at(e - 1, "converged") == 1)
              candidates.push_back(k);
          }
        std::vector<std::size_t> chosen;
        for (unsigned int j = 0; j < n_steps && !candidates.empty(); ++j)
          {
            const std::size_t k = candidates[std::min(candidates.size() - 1, std::size_t(j * candidates.size() / n_steps))];
            if (chosen.empty() || chosen.back() != k)
              chosen.push_back(k);
          }
        CsvTable c({"increment", "step", "iteration", "residual"});
        c.set_comment("source", source_label(file));
        for (const auto k : chosen)
          {
            const auto [b, e] = increments[k];
            for (std::size_t i = b; i < e; ++i)
              {
                c.add_row({double(k), t.at(i, "step"), t.at(i, "iteration"), t.at(i, "residual")});
                const double prev = i > b ? t.at(i - 1, "residual") : 0.0;
                rates.add_row({double(r), double(k), t.at(i, "step"), t.at(i, "iteration"), t.at(i, "residual"),
                               prev > 0 ? t.at(i, "residual") / prev : 0.0,
                               prev > 0 ? t.at(i, "residual") / (prev * prev) : 0.0});
              }
          }
        const fs::path csv = stage / ("newton_" + file_label(label) + ".csv");
        c.write(csv);
        auto &panel = fig.panels[r];
        panel.title = label;
        panel.xlabel = "Newton iteration";
        panel.ylabel = "|R| / (p0 W)";
        panel.logy = true;
        panel.commands = {"set key top right", "set format y '10^{%L}'"};
        for (const auto k : chosen)
          {
            const auto step = t.at(increments[k].first, "step");
            std::ostringstream sel, title;
            sel << "(column('increment') == " << k << " ? column('residual') : 1/0)";
            title << "step " << step;
            panel.series.push_back({csv, "iteration", sel.str(), title.str(), "linespoints", "pt 7 ps 0.8 lw 1.5"});
          }
        std::cout << "  " << label << ": " << chosen.size() << " increments of " << candidates.size()
                  << " with >= 3 iterations (" << file.string() << ")\n";
      }
    rates.write(stage / "newton_rates.csv");
    std::string message;
    const bool drawn = render_png(fig, stage / "newton.png", &message);
    staged.commit();
    if (!drawn)
      std::cerr << "warning: newton.png not drawn: " << message << "\n";
    else
      std::cout << "wrote " << (out / "newton.png").string() << "\n";
    return 0;
  }
} // namespace microplast::fe

// @sect3{The main function}
//
//   microplast-fe-biaxial [parameters.prm] [--set "Section/Entry=value"]...
//   microplast-fe-biaxial --print-parameters
namespace
{
  // deal.II writes "... the entry named <Width> ..." or "... entry <Width> ...".
  std::string entry_named_in(const std::string &message)
  {
    for (const char *key : {"entry named <", "entry <", "the name <"})
      {
        const auto k = message.find(key);
        if (k != std::string::npos)
          {
            const auto b = k + std::string(key).size(), e = message.find('>', b);
            if (e != std::string::npos)
              return message.substr(b, e - b);
          }
      }
    return "(entry named in the message)";
  }

  int run_program(int argc, char **argv)
  {
    using namespace microplast;
    using namespace microplast::fe;
    std::string file = std::string(MICROPLAST_FE_SOURCE_DIR) + "/parameters.prm";
    // An empty argument is refused naming the option before it (as the CLI11 programs do, support/error.hpp):
    // an empty parameter file gave "error: : field '(file)': does not exist", `chart --out ''` a filesystem
    // error with exit 1.
    struct EmptyArgument : InputError
    {
      EmptyArgument(const std::string &option, const std::string &what)
        : InputError("command line", option, what)
      {}
    };
    refuse_empty_arguments<EmptyArgument>(argc, argv);
    if (argc > 1 && std::string(argv[1]) == "chart")
      return run_chart(std::vector<std::string>(argv + 2, argv + argc));
    if (argc > 1 && std::string(argv[1]) == "newton-chart")
      return run_newton_chart(std::vector<std::string>(argv + 2, argv + argc));
    std::vector<std::string> overrides;
    bool print = false;
    for (int i = 1; i < argc; ++i)
      {
        const std::string a = argv[i];
        if (a == "--set")
          {
            if (i + 1 >= argc) // (was "unknown option")
              throw InputError("command line", a, "needs a value: --set 'Section/Entry=value'");
            overrides.push_back(argv[++i]);
          }
        else if (a == "--print-parameters")
          print = true;
        else if (a == "--help" || a == "-h")
          {
            std::cout << "usage: microplast-fe-biaxial [parameters.prm] [--set 'Section/Entry=value']... "
                         "[--print-parameters]\n"
                         "       microplast-fe-biaxial chart --out DIR --fe LABEL=curve.csv... [--dem LABEL=series.csv...] "
                         "[--dem-manifest FILE] [--dem-dir DIR] [--p Pa] [--dem-window eps] [--ratio-max R]\n"
                         "       microplast-fe-biaxial newton-chart --out DIR --run LABEL=newton.csv... [--steps N]\n";
            return 0;
          }
        else if (!a.empty() && a[0] == '-')
          throw InputError("command line", a, "unknown option");
        else
          file = a;
      }
    ParameterHandler prm;
    Parameters::declare(prm);
    if (print)
      {
        if (Utilities::MPI::this_mpi_process(MPI_COMM_WORLD) == 0)
          prm.print_parameters(std::cout, ParameterHandler::PRM);
        return 0;
      }
    if (!fs::exists(file))
      throw InputError(file, "(file)", "does not exist");
    {
      std::ifstream in(file);
      try
        {
          prm.parse_input(in, file, "", false);
        }
      catch (const std::exception &e)
        {
          // deal.II's message names the line and the entry; keep its core.
          const std::string what = short_message(e);
          throw InputError(file, entry_named_in(what), what);
        }
    }
    std::set<std::string> set_on_command_line;
    for (const std::string &o : overrides)
      {
        const auto eq = o.find('='), slash = o.rfind('/', eq);
        if (eq == std::string::npos || slash == std::string::npos)
          throw InputError("command line", o, "expected --set 'Section/Entry=value'");
        const std::string section = o.substr(0, slash), entry = o.substr(slash + 1, eq - slash - 1),
                          value = o.substr(eq + 1);
        for (const auto &s : Utilities::split_string_list(section, '/'))
          prm.enter_subsection(s);
        try
          {
            prm.set(entry, value);
          }
        catch (const std::exception &e)
          {
            throw InputError("command line", section + "/" + entry,
                             std::string("rejected value '") + value + "': " + short_message(e));
          }
        for (std::size_t k = 0; k < Utilities::split_string_list(section, '/').size(); ++k)
          prm.leave_subsection();
        set_on_command_line.insert(section + "/" + entry);
      }
    Parameters par;
    par.file = file;
    par.set_on_command_line = set_on_command_line;
    par.parse(prm);
    BiaxialTest test(par);
    test.run();
    return 0;
  }
} // namespace

int main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  try
    {
      return run_program(argc, argv);
    }
  catch (const microplast::InputError &e)
    {
      std::cerr << "error: " << e.what() << "\n";
      return 2;
    }
  catch (const std::exception &e)
    {
      std::cerr << "error: " << e.what() << "\n";
      return 1;
    }
}
