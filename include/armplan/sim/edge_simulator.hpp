#pragma once
/// \file
/// Electrical energy of one rest-to-rest roadmap edge: the arm, its DC motors and the controller
/// integrated together with fixed-step RK4. The state is
///   x = [q, q̇, i, E, E_cu, E_fr]  (each n long)
/// with E the electrical energy drawn per joint, E_cu the copper loss ∫R i² dt and E_fr the
/// friction loss (joint viscous + Coulomb + reflected rotor viscous) per joint.

#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "armplan/actuation/controller.hpp"
#include "armplan/actuation/dc_motor.hpp"
#include "armplan/actuation/reference_profile.hpp"
#include "armplan/config.hpp"
#include "armplan/robot/model.hpp"
#include "armplan/robot/workspace.hpp"
#include "armplan/sim/rk4.hpp"

namespace armplan {

/// How the armature current is integrated.
enum class ElectricalModel {
  /// i is an RK4 state. Explicit RK4 is stable only for dt <= 2.785·τ with τ the electrical
  /// time constant (L/R, or τ_c with the current loop of the FeedforwardPD law), so a larger
  /// dt is refused at construction with the limit in the message.
  Dynamic,
  /// Quasi-static current i = (V − K_e·N·q̇)/R (the L → 0 limit, error O(L/R / T_edge)): the
  /// stiff mode for realistic motors with L/R ≈ 0.3 ms at dt = 1 ms. L·di_ff/dt is not fed
  /// forward and the magnetic energy ½·L·i² is not counted in this mode.
  QuasiStatic,
  /// Dynamic if dt is stable for every motor, otherwise QuasiStatic.
  Auto,
};

/// How a roadmap's edge energies are obtained.
enum class EnergyEvaluation {
  /// Every edge simulated with RK4 (for exports that need every simulated energy).
  Eager,
  /// The nominal energy where it is exact (EdgeSimulator::nominalEnergy), RK4 elsewhere.
  Fast,
  /// The nominal energy of every edge where the nominal motion is within the limits, exact or
  /// not (saturation, the ThesisP law, a plant mismatch), RK4 elsewhere; a planner
  /// then simulates with RK4 the edges of each path it finds that are not simulated yet,
  /// re-prices them and replans, until the path it returns is simulated throughout. The
  /// default: attaching a configuration and world updates price edges without RK4.
  Lazy,
};

/// How the simulated arm (the plant) differs from the model the controller inverts for its
/// feedforward and gains, as a real controller faces it. The identity by default; otherwise
/// the nominal energy is not exact and only the RK4 simulation gives an edge's energy.
struct ARMPLAN_API PlantMismatch {
  double payload_mass = 0.0;                              ///< unmodelled mass at the tool [kg]
  Eigen::Vector3d payload_com = Eigen::Vector3d::Zero();  ///< where, in the tool frame [m]
  double mass_scale = 1.0;      ///< every link's mass and inertia × this, > 0
  double friction_scale = 1.0;  ///< every joint's viscous and Coulomb friction × this, >= 0
  [[nodiscard]] bool identity() const {
    return payload_mass == 0.0 && mass_scale == 1.0 && friction_scale == 1.0;
  }
};

/// Integration settings. Plain data; validated by EdgeSimulator.
struct ARMPLAN_API SimulationParams {
  /// Largest RK4 step [s], > 0. Each edge uses T / ceil(T / dt), so the last step ends on
  /// the reference's end.
  double dt = 1e-3;
  ElectricalModel electrical = ElectricalModel::Dynamic;
  bool regeneration = false;                             ///< count negative power as η·p (else 0)
  double regeneration_efficiency = 0.7;                  ///< η in [0, 1]
  EnergyEvaluation evaluation = EnergyEvaluation::Lazy;  ///< roadmap energies
  PlantMismatch plant{};                                 ///< simulated arm vs the model
};

/// Largest |RK4 amplification| <= 1 on the negative real axis: stable iff dt·R/L <= this.
inline constexpr double kRk4RealStabilityLimit = 2.785293563405282;

/// Why an edge simulation ended.
enum class EdgeStatus {
  Ok,             ///< settled within tolerance and locked
  Diverged,       ///< tracking error or speed left the plausible range
  NonFinite,      ///< NaN or Inf in the state
  CurrentLimit,   ///< |i| exceeded the motor's current_limit
  TorqueLimit,    ///< |N·K_t·i| exceeded the joint's effort limit
  SettleTimeout,  ///< not within tolerance max_settle_time after the reference ended
  TooLong,        ///< needs more than 10^8 RK4 steps (only where simulate() would throw)
};

/// Short human-readable name of a status ("ok", "diverged", ...).
[[nodiscard]] ARMPLAN_API const char* toString(EdgeStatus status);

/// Result of one edge. On failure `energy` is +∞ and the per-joint figures describe the state
/// when the simulation stopped (for diagnostics only).
struct [[nodiscard]] ARMPLAN_API EdgeResult {
  EdgeStatus status = EdgeStatus::Ok;
  double energy = 0.0;  ///< total electrical energy [J] (+∞ on failure)
  /// Per joint [J]: drawn during the edge by motors already energized at q0 with the holding
  /// current (the energizing ½·L·i₀² is counted once per path, see energizeEnergy()).
  Eigen::VectorXd joint_energy;
  Eigen::VectorXd copper_loss;  ///< ∫ R i² dt per joint [J]
  Eigen::VectorXd friction_loss;  ///< ∫ (F_v + N²B_m) q̇² + F_s q̇ tanh(q̇/ε) dt per joint [J]
  Eigen::VectorXd initial_current;  ///< holding current at the start [A]
  Eigen::VectorXd final_current;    ///< at lock [A]
  Eigen::VectorXd final_q;          ///< at lock [rad|m]
  Eigen::VectorXd final_qd;         ///< at lock [rad/s|m/s]
  double motion_duration = 0.0;     ///< reference duration T [s]
  double duration = 0.0;            ///< T + settle time until lock [s]
  double peak_current = 0.0;        ///< max |i| over joints and steps [A]
  double max_tracking_error = 0.0;  ///< max |q_ref − q| over joints and steps [rad|m]
  bool saturated = false;           ///< the voltage limit clipped the law at some stage
  int steps = 0;                    ///< RK4 steps taken

  [[nodiscard]] bool ok() const { return status == EdgeStatus::Ok; }
};

/// Time series of one edge, sampled at every step (for reports). Row-major: sample k, joint j
/// at index k·n + j.
struct ARMPLAN_API EdgeTrace {
  int dof = 0;
  std::vector<double> t;        ///< [s]
  std::vector<double> q, qd;    ///< [rad|m], [rad/s|m/s]
  std::vector<double> current;  ///< [A]
  std::vector<double> voltage;  ///< [V]
  std::vector<double> energy;   ///< cumulative electrical energy per joint [J]
  void clear(int n);
  [[nodiscard]] size_t samples() const { return t.size(); }
};

/// The nominal energy of an edge: what the motors draw when the arm follows the quintic
/// reference exactly. With the FeedforwardPD law the feedforward inverts the model, so the
/// simulated arm tracks the reference to within integration error and this equals the RK4
/// simulation's energy without integrating anything: τ(t) from inverse dynamics on the
/// reference, i = τ/(N·K_t), V = R·i + K_e·N·q̇ (+ L·di/dt with dynamic current), and per joint
/// E_j = ∫₀ᵀ p_j dt over p_j = V_j·i_j clipped to 0 (or η·p_j with regeneration) where negative,
/// the same per-edge convention as EdgeResult (motors energized at the start, see
/// EdgeSimulator::energizeEnergy()).
struct [[nodiscard]] ARMPLAN_API NominalEnergy {
  EdgeStatus status =
      EdgeStatus::Ok;            ///< CurrentLimit / TorqueLimit if the nominal motion exceeds one
  double energy = 0.0;           ///< [J] (+∞ when status is not Ok)
  Eigen::VectorXd joint_energy;  ///< per joint [J]
  double duration = 0.0;         ///< reference duration T [s]
  double error_estimate = 0.0;   ///< bound on the quadrature error of `energy` [J]
  int dynamics_calls = 0;        ///< inverse-dynamics evaluations used
  /// The RK4 simulation reproduces this value (to its own integration error): FeedforwardPD,
  /// the inductance fed forward with dynamic current, no plant mismatch, no voltage limit
  /// reached, the quadrature converged. Otherwise only simulate() is authoritative.
  bool exact = true;
  [[nodiscard]] bool ok() const { return status == EdgeStatus::Ok; }
};

class EdgeSimulator;

/// Per-thread scratch of an EdgeSimulator. Buffers grow to the longest edge seen, then every
/// further edge of that length or shorter is allocation-free per step.
struct ARMPLAN_API EdgeWorkspace {
  explicit EdgeWorkspace(const EdgeSimulator& sim);

  Workspace dyn;
  Rk4Scratch<Eigen::VectorXd> rk;
  Eigen::VectorXd x, tau, qdd, q_ref, qd_ref, qdd_ref, q_goal, v, cur, kp, kd, hold_v;
  Eigen::MatrixXd M;
  QuinticProfile profile;
  // Reference and feedforward voltage on the half-step grid, sample-major (k·n + j).
  std::vector<double> grid_q, grid_qd, grid_v, grid_iff;
  // Nominal energy: panels to refine, Legendre coefficients of τ and dτ/dx per joint, the
  // reference and τ at the panel's nodes, q̇ and q̈ on the sign-change grid, τ and dτ/dx on the
  // grid and dτ/dx at the nodes, and the batched dynamics' scratch.
  std::vector<std::pair<double, double>> panels;
  std::vector<double> coef, dcoef, node_q, node_qd, node_qdd, node_tau, sign_qd, sign_qdd,
      panel_values, batch;
};

/// Immutable simulator of rest-to-rest edges for one arm + motors + controller + integrator.
/// Thread-safe: call simulate() concurrently with one EdgeWorkspace per thread.
class ARMPLAN_API EdgeSimulator {
 public:
  /// Validates the motors (one per joint), controller and integration settings; the motors'
  /// reflected rotor inertia N²·J_m and viscous friction N²·B_m are added to the arm's joint
  /// armature and viscous friction. Throws armplan::Error naming the field, and for an
  /// unstable dt with ElectricalModel::Dynamic gives the stable limit.
  EdgeSimulator(const RobotModel& arm, std::vector<MotorParams> motors,
                ControllerParams controller = {}, SimulationParams sim = {});

  /// Simulates the move q0 → q1 (rest to rest, the quintic reference). Fills `trace` if given.
  EdgeResult simulate(EdgeWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q0,
                      const Eigen::Ref<const Eigen::VectorXd>& q1,
                      EdgeTrace* trace = nullptr) const;
  /// Simulates the arm tracking any reference that ends at rest (e.g. a SmoothTrajectory): the
  /// arm starts on the reference at t = 0 (its position and velocity), the motors carry the
  /// feedforward current there, and the run ends when the joints lock at the reference's end.
  /// Throws armplan::Error for a reference of another dof or a duration that is not finite,
  /// > 0 and below 10^8 steps.
  EdgeResult simulate(EdgeWorkspace& ws, const JointReference& reference,
                      EdgeTrace* trace = nullptr) const;

  /// The nominal energy of q0 → q1 (see NominalEnergy) by panel-wise Legendre interpolation of
  /// τ(t) on 16 Gauss–Legendre nodes, panels bisected until the series' tail is below
  /// `tolerance` relative, and the power's sign changes located on the interpolant so that the
  /// clipped integrand is integrated piecewise-smooth. Typically 48–96 inverse-dynamics calls
  /// per edge where simulate() needs thousands of dynamics calls.
  NominalEnergy nominalEnergy(EdgeWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q0,
                              const Eigen::Ref<const Eigen::VectorXd>& q1,
                              double tolerance = 1e-8) const;
  /// The nominal energies of q0 → q1 and q1 → q0, equal bit for bit to two nominalEnergy()
  /// calls, from one set of inverse-dynamics calls: the rigid-body torque is even in q̇, so one
  /// direction's torque is the other's at the mirrored time (friction, odd in q̇, is added in
  /// closed form). About the dynamics of one edge for both.
  std::array<NominalEnergy, 2> nominalEnergyBothWays(EdgeWorkspace& ws,
                                                     const Eigen::Ref<const Eigen::VectorXd>& q0,
                                                     const Eigen::Ref<const Eigen::VectorXd>& q1,
                                                     double tolerance = 1e-8) const;
  /// The nominal energy of any reference (the same integral and panels, started on every
  /// smooth piece between its breakpoints): what the motors draw when the arm follows it
  /// exactly, motors energized at its start.
  NominalEnergy nominalEnergy(EdgeWorkspace& ws, const JointReference& reference,
                              double tolerance = 1e-8) const;

  /// The feedforward motor commands that drive the arm through the state (q, q̇, q̈), as the
  /// nominal energy prices them: current i_j = τ_j / (N_j·K_t,j) [A] with τ the inverse
  /// dynamics of model() (friction included) and voltage u_j = R_j·i_j + N_j·K_e,j·q̇_j [V]
  /// (without L·di/dt, which is small at quasi-static current). With a trajectory's
  /// sample(t), what a 1 kHz loop sends its drives. `dyn` is a Workspace of model();
  /// allocation-free.
  void motorCommands(Workspace& dyn, const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& qd,
                     const Eigen::Ref<const Eigen::VectorXd>& qdd,
                     Eigen::Ref<Eigen::VectorXd> current,
                     Eigen::Ref<Eigen::VectorXd> voltage) const;

  /// Energy [J] that energizes the motors holding the arm at rest at q: Σ_j ½·L_j·i_j² with
  /// i_j the holding current (0 with quasi-static current). Edge energies assume the motors are
  /// already energized, since the current is continuous from one edge to the next, so a path's
  /// energy is this at its first node plus the sum of its edges. Optionally per joint.
  double energizeEnergy(EdgeWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                        Eigen::VectorXd* per_joint = nullptr) const;

  /// The arm with the motors' reflected inertia and friction: the model the controller
  /// inverts and the planner's nominal energies use.
  [[nodiscard]] const RobotModel& model() const { return *model_; }
  /// The arm that is integrated: model() with SimulationParams::plant applied.
  [[nodiscard]] const RobotModel& plant() const { return plant_ ? *plant_ : *model_; }
  [[nodiscard]] const std::vector<MotorParams>& motors() const { return motors_; }
  [[nodiscard]] const ControllerParams& controller() const { return controller_; }
  [[nodiscard]] const SimulationParams& simulation() const { return sim_; }
  /// The electrical model actually used (Auto resolved).
  [[nodiscard]] ElectricalModel electricalModel() const { return electrical_; }
  /// Largest dt [s] that is stable with dynamic current: 2.785·min_j τ_j, τ_j = L_j/R_j, or
  /// the current-loop time constant when that is shorter (FeedforwardPD).
  [[nodiscard]] double stableStepLimit() const;
  /// Largest dt [s] for which RK4 keeps every joint's linearised tracking loop stable about
  /// rest: D_jj·ë + b·ė + k·e = 0 with b the PD loop's, the back-EMF's (quasi-static current) and
  /// friction's damping (viscous, plus the Coulomb smoothing's slope F_s/ε, steepest at q̇ = 0),
  /// k the loop stiffness, and D_jj the joint's smallest inertia over the joint space. A larger
  /// simulation dt is refused at construction. Optionally names the worst joint and term.
  [[nodiscard]] double mechanicalStepLimit(int* worst_joint = nullptr,
                                           std::string* worst_term = nullptr) const;
  /// κ of the consistent bound E >= κ·max(0, ΔPE): min(1, min_j K_e/K_t) without regeneration;
  /// with regeneration 1 if every K_e == K_t (relative 1e-12), otherwise 0.
  [[nodiscard]] double energyBoundFactor() const;

 private:
  friend struct EdgeWorkspace;
  friend class EdgeRun;
  struct Run;  ///< one edge's integration (edge_run.cpp)
  std::unique_ptr<RobotModel> model_;
  std::unique_ptr<RobotModel> plant_;  ///< null when SimulationParams::plant is the identity
  std::vector<MotorParams> motors_;
  ControllerParams controller_;
  SimulationParams sim_;
  ElectricalModel electrical_ = ElectricalModel::Dynamic;
  /// Electrical time constant [s] of joint j as seen by the PD loop (current loop included).
  [[nodiscard]] double loopTimeConstant(int j) const;
  /// The nominal energy of `reference` into *forward (if not null) and of `reference` run
  /// backward in time, ref(T − t), into *backward (if not null).
  void nominalEnergies(EdgeWorkspace& ws, const JointReference& reference, double tolerance,
                       NominalEnergy* forward, NominalEnergy* backward) const;
  /// The rest-to-rest quintic q0 → q1 in ws.profile (sizes checked, `who` names the caller).
  const JointReference& edgeReference(EdgeWorkspace& ws,
                                      const Eigen::Ref<const Eigen::VectorXd>& q0,
                                      const Eigen::Ref<const Eigen::VectorXd>& q1,
                                      const char* who) const;

  // Per joint: N·K_t, K_e·N, R/(N·K_t), coupled viscous, Coulomb (model, then plant),
  // bandwidth, current-loop gain.
  Eigen::VectorXd nkt_, ken_, volts_per_torque_, viscous_, coulomb_, plant_viscous_, plant_coulomb_,
      omega_, kc_;
};

}  // namespace armplan
