#pragma once
// The contract between the material models and everything that calls them
// (UMAT adapter, material-point driver, benchmarks, accuracy charts).
//
// Tensors are 6-vectors in Mandel (Kelvin) notation, order
//   [11, 22, 33, sqrt2*12, sqrt2*13, sqrt2*23],
// TENSION POSITIVE (as FE codes store them). Models convert to
// compression-positive soil invariants (p, q) internally, at one place.
// Abaqus conventions (engineering shear, NTENS) live in material/umat only.
//
// Integration returns a value (Result): stress, state, tangent, a status and
// a suggested step ratio that the UMAT adapter turns into PNEWDT.
#include <Eigen/Core>
#include <array>
#include <limits>
#include <map>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace microplast {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

/// Outcome of one integration. Only converged and converged_unreliable carry
/// a usable stress; every other status leaves stress = stress_n (finite) and
/// suggested_step_ratio < 1.
enum class Status : int {
  converged = 0,              ///< reliable result
  converged_unreliable = 1,   ///< usable, but the caller should cut the step (ratio < 1)
  max_iterations = 2,         ///< local Newton or substepping did not converge
  non_finite_input = 3,       ///< NaN or inf in stress, state or strain increment
  inadmissible_state = 4,     ///< state outside its bounds (e.g. p < p_min that cannot be returned)
  inadmissible_parameters = 5 ///< parameters outside their bounds
};
constexpr bool is_success(Status s) {
  return s == Status::converged || s == Status::converged_unreliable;
}
const char* to_string(Status s);

/// none; elastic: D at the start (implicit) or end (explicit) state;
/// consistent: the derivative of the returned stress with respect to the
/// strain increment (implicit: from the linearised return; explicit
/// integrators: differences of their own update, 12 extra updates);
/// continuum: D_ep at the end state for the explicit integrators (the
/// consistent tangent for the implicit one; elastic steps D).
enum class TangentRequest { none, elastic, consistent, continuum };

enum class IntegratorKind {
  implicit_backward_euler,  ///< closest-point projection, consistent algorithmic tangent
  explicit_substepping,     ///< Sloan, Abbo & Sheng (2001) modified Euler with error control + drift correction
  forward_euler             ///< one explicit step, no error control (the baseline that fails)
};
const char* to_string(IntegratorKind k);

struct IntegrationOptions {
  IntegratorKind integrator = IntegratorKind::implicit_backward_euler;
  TangentRequest tangent = TangentRequest::consistent;
  double yield_tolerance = 1e-10;    ///< |f| at convergence (normalised yield value)
  double substep_tolerance = 1e-4;   ///< STOL: relative stress error per substep (explicit); local error ~0.24 STOL (docs/accuracy.md)
  int max_iterations = 50;           ///< local Newton iterations (implicit)
  int max_substeps = 100000;         ///< explicit substepping
  /// Implicit backward Euler only; 0 = off (the default). > 0: every converged step is also taken on a
  /// finer path (its elastic part up to the yield surface and its plastic rest, each in two halves;
  /// two halves where one part is empty), and its local error is estimated from the difference (local
  /// error O(de^2)): E = 2 max(|sigma_1 - sigma_fine| / max(|sigma_fine|, p_min), |ln p_x,1 - ln p_x,fine|).
  /// A step with E > step_error_tolerance is converged_unreliable with suggested_step_ratio =
  /// 0.9 tol/E in [0.1, 0.9] (the host retries with that fraction: PNEWDT); where the finer path does
  /// not converge regularly E is infinity and the step is not flagged. Costs two to four more returns
  /// per call, without tangent (docs/models/integrators.md, "Step error control").
  double step_error_tolerance = 0;
};

/// One row of a model's parameter or state table: drives validation, the
/// STATEV layout, CSV headers and the docs tables.
struct VariableInfo {
  std::string_view name;         ///< glossary name, e.g. "kappa", "N", "p_x"
  std::string_view unit;         ///< "Pa", "1", "deg"
  double lower;                  ///< physical lower bound (inclusive)
  double upper;                  ///< physical upper bound (inclusive); infinity for none
  std::string_view description;  ///< one line, with the paper's equation number where taken from it
};

constexpr int max_state_variables = 16;
using StateVector = std::array<double, max_state_variables>;

struct Result {
  Vector6 stress = Vector6::Zero();  ///< at the end of the step, tension positive
  StateVector state{};               ///< at the end of the step (first state_table().size() used)
  Matrix6 tangent = Matrix6::Zero(); ///< d stress / d strain (Mandel), as requested
  Status status = Status::converged;
  double suggested_step_ratio = 1.0; ///< < 1: retry with this fraction of the increment (PNEWDT)
  int iterations = 0;                ///< Newton iterations (implicit) or substeps (explicit)
  bool plastic = false;              ///< the step was (partly) plastic
  /// IntegrationOptions::step_error_tolerance > 0 (implicit): the step's local error estimate E;
  /// infinity where a step of the finer path did not converge regularly (then not flagged); 0 when
  /// not estimated (option off, or a result of the internal cuts or the tension apex).
  double local_error_estimate = 0;
  /// Explicit substepping, consistent tangent: true where a column of the tangent had to difference
  /// two perturbed updates that take different substep decisions (neither replays at the other's
  /// accuracy; integrators::detail::neighbour_difference_tangent), so that it may cross a jump of
  /// the update of ~STOL |sigma| (docs/models/integrators.md, "Tangent"). The UMAT says so in its
  /// message (microplast_umat_last_error); stress, state and status are unaffected.
  bool tangent_rough = false;
};

/// Initial conditions of a material point.
struct InitialConditions {
  Vector6 stress = Vector6::Zero();  ///< tension positive
  double overconsolidation_ratio = 1.0;  ///< p_x / p at the start (1 = on the yield surface)
  double void_ratio = std::numeric_limits<double>::quiet_NaN();  ///< NaN: the model's default
};

/// Parameter values by name (the model's parameter table). Options are
/// numeric codes documented in the table (e.g. flow_rule 0 = associated,
/// 1 = stress_dilatancy; invariants 0 = plane_2d, 1 = 3d).
using ParameterSet = std::map<std::string, double, std::less<>>;

class Model {
 public:
  virtual ~Model() = default;
  virtual std::string_view name() const = 0;
  virtual std::span<const VariableInfo> parameter_table() const = 0;
  /// STATEV layout: index i of StateVector is state_table()[i].
  virtual std::span<const VariableInfo> state_table() const = 0;
  /// Current parameter values, in parameter_table() order.
  virtual ParameterSet parameters() const = 0;

  virtual StateVector initial_state(const InitialConditions& ic) const = 0;

  /// Integrates the constitutive equations over one strain increment
  /// (Mandel, tension positive). Never throws, never returns NaN.
  virtual Result integrate(const Vector6& stress_n, const StateVector& state_n,
                           const Vector6& strain_increment,
                           const IntegrationOptions& options) const = 0;

  /// Yield value f(stress, state): <= 0 elastic, normalised (dimensionless).
  virtual double yield_value(const Vector6& stress, const StateVector& state) const = 0;
  /// Elastic stiffness at (stress, state), Mandel.
  virtual Matrix6 elastic_tangent(const Vector6& stress, const StateVector& state) const = 0;
};

/// A parameter set make_model refuses because of one named parameter: unknown,
/// missing, outside its table's bounds, or failing a check between parameters
/// (modified Cam-clay's kappa < lambda names kappa). A reader of a file turns
/// parameter() into the field it names (material/io: "<section>.<parameter>").
class ParameterError : public std::invalid_argument {
 public:
  ParameterError(std::string parameter, const std::string& what)
      : std::invalid_argument(what), parameter_(std::move(parameter)) {}
  const std::string& parameter() const noexcept { return parameter_; }

 private:
  std::string parameter_;
};

/// Builds a model by name ("microstructural", "modified_cam_clay",
/// "original_cam_clay", "linear_elastic") from a parameter set. Missing
/// parameters take the table's documented default where it has one; a value
/// outside its bounds throws ParameterError (a std::invalid_argument) whose
/// message names the parameter and the allowed range; an unknown model name
/// throws std::invalid_argument.
std::unique_ptr<Model> make_model(std::string_view model_name, const ParameterSet& parameters);

}  // namespace microplast
