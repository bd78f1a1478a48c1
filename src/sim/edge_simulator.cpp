// The RK4 closed-loop simulation of the arm, its motors and the controller along a reference.
#include "armplan/sim/edge_simulator.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <sstream>
#include <string>

#include "armplan/error.hpp"
#include "armplan/robot/dynamics.hpp"

#include <Eigen/Eigenvalues>

namespace armplan {
namespace {

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

void requirePositive(double v, const char* field) {
  if (!std::isfinite(v) || v <= 0.0)
    throw Error(std::string(field) + " must be finite and > 0, got " + fmt(v));
}

}  // namespace

const char* toString(EdgeStatus status) {
  switch (status) {
    case EdgeStatus::Ok:
      return "ok";
    case EdgeStatus::Diverged:
      return "diverged";
    case EdgeStatus::NonFinite:
      return "non-finite state";
    case EdgeStatus::CurrentLimit:
      return "current limit exceeded";
    case EdgeStatus::TorqueLimit:
      return "torque limit exceeded";
    case EdgeStatus::SettleTimeout:
      return "settle timeout";
    case EdgeStatus::TooLong:
      return "too long to simulate";
  }
  return "unknown";
}

void EdgeTrace::clear(int n) {
  dof = n;
  t.clear();
  q.clear();
  qd.clear();
  current.clear();
  voltage.clear();
  energy.clear();
}

EdgeWorkspace::EdgeWorkspace(const EdgeSimulator& sim) : dyn(sim.model()) {
  const int n = sim.model().dof();
  rk.resize(6 * n);
  x.setZero(6 * n);
  tau.setZero(n);
  qdd = q_ref = qd_ref = qdd_ref = q_goal = v = cur = kp = kd = hold_v = tau;
  M.setZero(n, n);
}

EdgeSimulator::EdgeSimulator(const RobotModel& arm, std::vector<MotorParams> motors,
                             ControllerParams controller, SimulationParams sim)
    : motors_(std::move(motors)), controller_(controller), sim_(sim) {
  const int n = arm.dof();
  if (static_cast<int>(motors_.size()) != n)
    throw Error("motors: expected " + std::to_string(n) + " (one per joint), got " +
                std::to_string(motors_.size()));
  for (int j = 0; j < n; ++j)
    validateMotor(motors_[static_cast<size_t>(j)],
                  "motor " + std::to_string(j + 1) + " (" + arm.joint(j).name + ")");
  requirePositive(controller_.bandwidth, "controller.bandwidth");
  requirePositive(controller_.damping_ratio, "controller.damping_ratio");
  requirePositive(controller_.thesis_kp, "controller.thesis_kp");
  requirePositive(controller_.min_duration, "controller.min_duration");
  requirePositive(controller_.current_loop_time_constant, "controller.current_loop_time_constant");
  requirePositive(controller_.position_tolerance, "controller.position_tolerance");
  requirePositive(controller_.velocity_tolerance, "controller.velocity_tolerance");
  requirePositive(controller_.divergence_error, "controller.divergence_error");
  if (!std::isfinite(controller_.max_settle_time) || controller_.max_settle_time < 0.0)
    throw Error("controller.max_settle_time must be finite and >= 0, got " +
                fmt(controller_.max_settle_time));
  requirePositive(sim_.dt, "simulation.dt");
  if (!(sim_.regeneration_efficiency >= 0.0 && sim_.regeneration_efficiency <= 1.0))
    throw Error("simulation.regeneration_efficiency must be in [0, 1], got " +
                fmt(sim_.regeneration_efficiency));

  RobotSpec spec = arm.spec();
  for (int j = 0; j < n; ++j) {
    const MotorParams& m = motors_[static_cast<size_t>(j)];
    JointSpec& js = spec.joints[static_cast<size_t>(j)];
    const double n2 = m.gear_ratio * m.gear_ratio;
    js.armature += n2 * m.rotor_inertia;
    js.viscous_friction += n2 * m.rotor_viscous;
  }
  const PlantMismatch& pm = sim_.plant;
  if (!(std::isfinite(pm.payload_mass) && pm.payload_mass >= 0.0))
    throw Error("simulation.plant.payload_mass must be finite and >= 0, got " +
                fmt(pm.payload_mass));
  if (!pm.payload_com.allFinite() || pm.payload_com.cwiseAbs().maxCoeff() > kMaxRobotDimension)
    throw Error("simulation.plant.payload_com must be finite and within " +
                fmt(kMaxRobotDimension) + " m");
  if (!(std::isfinite(pm.mass_scale) && pm.mass_scale > 0.0 && pm.mass_scale <= 1e3))
    throw Error("simulation.plant.mass_scale must be in (0, 1000], got " + fmt(pm.mass_scale));
  if (!(std::isfinite(pm.friction_scale) && pm.friction_scale >= 0.0 && pm.friction_scale <= 1e3))
    throw Error("simulation.plant.friction_scale must be in [0, 1000], got " +
                fmt(pm.friction_scale));
  if (!pm.identity()) {
    RobotSpec ps = spec;
    for (JointSpec& js : ps.joints) {
      js.mass *= pm.mass_scale;
      if (js.inertia) *js.inertia *= pm.mass_scale;
      js.viscous_friction *= pm.friction_scale;
      js.coulomb_friction *= pm.friction_scale;
    }
    RigidBodyInertia load{ps.payload.mass, ps.payload.com, ps.payload.inertia};
    mergeInto(load, RigidBodyInertia{pm.payload_mass, pm.payload_com, Eigen::Matrix3d::Zero()});
    ps.payload.mass = load.mass;
    ps.payload.com = load.com;
    ps.payload.inertia = load.inertia;
    plant_ = std::make_unique<RobotModel>(std::move(ps));
  }
  model_ = std::make_unique<RobotModel>(std::move(spec));

  const double limit = stableStepLimit();
  electrical_ = sim_.electrical;
  if (electrical_ == ElectricalModel::Auto)
    electrical_ = sim_.dt <= limit ? ElectricalModel::Dynamic : ElectricalModel::QuasiStatic;
  if (electrical_ == ElectricalModel::Dynamic && sim_.dt > limit) {
    int worst = 0;
    for (int j = 1; j < n; ++j)
      if (loopTimeConstant(j) < loopTimeConstant(worst)) worst = j;
    throw Error("simulation.dt = " + fmt(sim_.dt) +
                " s is unstable for explicit RK4 with dynamic motor current: motor " +
                std::to_string(worst + 1) + " has an electrical time constant of " +
                fmt(loopTimeConstant(worst)) + " s, so dt must be <= " + fmt(limit) +
                " s (2.785 time constants); use a smaller dt or electrical: quasi_static");
  }

  nkt_.resize(n);
  ken_.resize(n);
  volts_per_torque_.resize(n);
  viscous_.resize(n);
  coulomb_.resize(n);
  plant_viscous_.resize(n);
  plant_coulomb_.resize(n);
  omega_.resize(n);
  kc_.resize(n);
  for (int j = 0; j < n; ++j) {
    const MotorParams& m = motors_[static_cast<size_t>(j)];
    nkt_[j] = m.torquePerAmp();
    ken_[j] = m.voltsPerJointSpeed();
    volts_per_torque_[j] = m.resistance / nkt_[j];
    viscous_[j] = model_->joint(j).viscous_friction;
    coulomb_[j] = model_->joint(j).coulomb_friction;
    plant_viscous_[j] = plant().joint(j).viscous_friction;
    plant_coulomb_[j] = plant().joint(j).coulomb_friction;
    omega_[j] = controller_.bandwidth;
    kc_[j] = 0.0;
    if (electrical_ == ElectricalModel::Dynamic) {
      if (controller_.law == ControlLaw::FeedforwardPD)
        kc_[j] = std::max(
            0.0, m.electricalTimeConstant() / controller_.current_loop_time_constant - 1.0);
      omega_[j] = std::min(omega_[j], controller_.damping_ratio / loopTimeConstant(j));
    }
  }

  // The mechanical loop must be stable too (see mechanicalStepLimit).
  int joint = 0;
  std::string term;
  const double mech = mechanicalStepLimit(&joint, &term);
  if (sim_.dt > mech)
    throw Error("simulation.dt = " + fmt(sim_.dt) + " s is unstable for explicit RK4: joint " +
                std::to_string(joint + 1) + " (" + model_->joint(joint).name + "), where " + term +
                ", needs dt <= " + fmt(mech) +
                " s; use a smaller dt (or, for Coulomb friction, a larger robot.coulomb_epsilon)");
}

namespace {

/// |R(z)| of the RK4 stability polynomial R(z) = 1 + z + z²/2 + z³/6 + z⁴/24.
double rk4Amplification(std::complex<double> z) {
  return std::abs(1.0 + z * (1.0 + z * (0.5 + z * (1.0 / 6.0 + z / 24.0))));
}

}  // namespace

double EdgeSimulator::mechanicalStepLimit(int* worst_joint, std::string* worst_term) const {
  const RobotModel& model = *model_;
  const int n = model.dof();
  const bool quasi = electrical_ == ElectricalModel::QuasiStatic;
  const double eps = model.spec().coulomb_epsilon;
  // Per-joint damping that does not scale with the inertia: back-EMF (quasi-static current)
  // and friction at q̇ = 0, where the Coulomb smoothing is steepest.
  Eigen::VectorXd b_emf(n), b_fr(n);
  for (int j = 0; j < n; ++j) {
    const MotorParams& m = motors_[static_cast<size_t>(j)];
    b_emf[j] = quasi ? nkt_[j] * ken_[j] / m.resistance : 0.0;
    b_fr[j] = plant_viscous_[j] + plant_coulomb_[j] / eps;
  }
  // The coupled linearised tracking error about rest at configuration q:
  //   D(q)·ë + B·ė + K·e = 0,  B = diag(b_pd + b_emf + b_fr),  K = diag(k),
  // with D the plant's and the PD gains from the model's diag(D(q)) as simulate() sets them.
  // Its 2n poles, at a fixed deterministic sample of configurations (a Halton set within the
  // limits), bound the step.
  Workspace ws(model);
  Eigen::MatrixXd D(n, n), Dm(n, n), A = Eigen::MatrixXd::Zero(2 * n, 2 * n);
  Eigen::VectorXd q(n), k(n), b(n);
  const int primes[] = {2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53};
  double best = std::numeric_limits<double>::infinity();
  int best_joint = 0;
  std::string best_term;
  for (int sample = 0; sample < 64; ++sample) {
    for (int j = 0; j < n; ++j) {
      const int base = primes[j % 16];
      double f = 1.0, r = 0.0;
      for (int i = sample + 1; i > 0; i /= base) {
        f /= base;
        r += f * (i % base);
      }
      const JointLimits& l = model.joint(j).limits;
      q[j] = l.lower + r * (l.upper - l.lower);
    }
    massMatrix(plant(), ws, q, D, true);
    if (plant_) massMatrix(model, ws, q, Dm, true);
    const Eigen::MatrixXd& Dgain = plant_ ? Dm : D;
    for (int j = 0; j < n; ++j) {
      const MotorParams& m = motors_[static_cast<size_t>(j)];
      if (controller_.law == ControlLaw::FeedforwardPD) {
        k[j] = omega_[j] * omega_[j] * Dgain(j, j);
        b[j] = 2.0 * controller_.damping_ratio * omega_[j] * Dgain(j, j);
      } else {
        k[j] = nkt_[j] * controller_.thesis_kp / m.resistance;
        b[j] = 0.0;
      }
      b[j] += b_emf[j] + b_fr[j];
    }
    const Eigen::MatrixXd Dinv = D.inverse();
    A.topRightCorner(n, n).setIdentity();
    A.bottomLeftCorner(n, n) = -Dinv * k.asDiagonal();
    A.bottomRightCorner(n, n) = -Dinv * b.asDiagonal();
    const Eigen::VectorXcd poles = Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues();
    double fastest = 0.0;
    for (Eigen::Index i = 0; i < poles.size(); ++i) fastest = std::max(fastest, std::abs(poles[i]));
    if (!(fastest > 0.0)) continue;
    auto stable = [&](double dt) {
      for (Eigen::Index i = 0; i < poles.size(); ++i)
        if (rk4Amplification(poles[i] * dt) > 1.0 + 1e-12) return false;
      return true;
    };
    double lo = 0.0, hi = 10.0 / fastest;
    if (stable(hi)) continue;
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      (stable(mid) ? lo : hi) = mid;
    }
    if (lo >= best) continue;
    best = lo;
    // The joint and term most to blame: the largest damping rate b_j / D_jj and its biggest part.
    for (int j = 0; j < n; ++j)
      if (b[j] / D(j, j) > b[best_joint] / D(best_joint, best_joint)) best_joint = j;
    const int j = best_joint;
    const double parts[] = {b_emf[j], b_fr[j], b[j] - b_emf[j] - b_fr[j]};
    const char* names[] = {"the back-EMF damping", "friction (Coulomb slope F_s/eps at rest)",
                           "the PD loop"};
    const int w = static_cast<int>(std::max_element(parts, parts + 3) - parts);
    best_term = std::string(names[w]) + " dominates (fastest pole " + fmt(fastest) + " 1/s)";
  }
  // 10 % margin for the configurations between the samples.
  best *= 0.9;
  if (worst_joint) *worst_joint = best_joint;
  if (worst_term) *worst_term = best_term;
  return best;
}

double EdgeSimulator::loopTimeConstant(int j) const {
  const double tau = motors_[static_cast<size_t>(j)].electricalTimeConstant();
  return controller_.law == ControlLaw::FeedforwardPD
             ? std::min(tau, controller_.current_loop_time_constant)
             : tau;
}

double EdgeSimulator::stableStepLimit() const {
  double tau = std::numeric_limits<double>::infinity();
  for (int j = 0; j < static_cast<int>(motors_.size()); ++j)
    tau = std::min(tau, loopTimeConstant(j));
  return kRk4RealStabilityLimit * tau;
}

double EdgeSimulator::energizeEnergy(EdgeWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                                     Eigen::VectorXd* per_joint) const {
  const RobotModel& model = *model_;
  const int n = model.dof();
  checkSize(model, q.size(), "EdgeSimulator::energizeEnergy: q");
  if (per_joint) per_joint->setZero(n);
  if (electrical_ == ElectricalModel::QuasiStatic) return 0.0;
  ws.qd_ref.setZero();
  ws.qdd_ref.setZero();
  ws.q_ref = q;
  inverseDynamics(model, ws.dyn, ws.q_ref, ws.qd_ref, ws.qdd_ref, ws.tau);
  double total = 0.0;
  for (int j = 0; j < n; ++j) {
    const double i = ws.tau[j] / nkt_[j];
    const double e = 0.5 * motors_[static_cast<size_t>(j)].inductance * i * i;
    if (per_joint) (*per_joint)[j] = e;
    total += e;
  }
  return total;
}

double EdgeSimulator::energyBoundFactor() const {
  if (sim_.regeneration) {
    for (const MotorParams& m : motors_)
      if (std::abs(m.back_emf_constant - m.torque_constant) >
          1e-12 * std::max(m.back_emf_constant, m.torque_constant))
        return 0.0;
    return 1.0;
  }
  double kappa = 1.0;
  for (const MotorParams& m : motors_)
    kappa = std::min(kappa, m.back_emf_constant / m.torque_constant);
  return kappa;
}

}  // namespace armplan
