// One edge's RK4 closed-loop integration as a resumable run: the reference grid, the
// feedforward voltage, the gains and the steps, each phase advanced a bounded amount at a
// time. EdgeSimulator::simulate runs it to the end in one go; EdgeRun in slices.
#include "armplan/sim/edge_run.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "../util/tanh.hpp"
#include "armplan/error.hpp"
#include "armplan/robot/dynamics.hpp"

namespace armplan {

/// One edge's integration: the voltage law, the coupled derivative, the bookkeeping and where
/// the run is.
struct EdgeSimulator::Run {
  enum class Phase { Grid, Voltage, Start, Integrate, Done };
  static constexpr int kVoltageSamplesPerUnit = 8;

  const EdgeSimulator& sim;
  EdgeWorkspace& ws;
  EdgeTrace* trace;
  const JointReference& ref;
  int n;
  bool quasi;
  double T;
  int motion_steps;
  double dt;
  int grid_samples;  // reference samples on the half-step grid
  int max_steps = 0;
  bool inductance_ff = false;
  // Step bookkeeping, written by the first stage of each step.
  int base_index = 0;
  double base_time = 0.0;
  bool first_stage = false;
  bool saturated = false;
  double max_error = 0.0;
  double peak_current = 0.0;
  EdgeStatus limit_status = EdgeStatus::Ok;
  // Progress.
  Phase phase = Phase::Grid;
  int cursor = 0;  // next grid or voltage sample
  int k = 0;       // RK4 steps taken
  EdgeStatus status = EdgeStatus::Ok;
  std::int64_t work = 0;

  /// Validates the reference and sizes the workspace (the only allocation, for a longer edge
  /// than any before).
  Run(const EdgeSimulator& s, EdgeWorkspace& w, EdgeTrace* tr, const JointReference& r)
      : sim(s),
        ws(w),
        trace(tr),
        ref(r),
        n(s.model().dof()),
        quasi(s.electrical_ == ElectricalModel::QuasiStatic),
        T(r.duration()) {
    checkSize(s.model(), r.dof(), "EdgeSimulator::simulate: the reference");
    if (!(std::isfinite(T) && T > 0.0))
      throw Error("EdgeSimulator::simulate: the reference's duration must be finite and > 0");
    if (!(T / s.sim_.dt <= 1e8))
      throw Error("EdgeSimulator::simulate: a reference of " + std::to_string(T) +
                  " s needs more than 10^8 steps of dt");
    // The step divides the motion exactly: dt = T / ceil(T / dt_max) <= dt_max, so the last
    // step ends on T and no hold time is added to reach a multiple of the step (which would
    // cost more than RK4's own O(dt^4) error).
    motion_steps = std::max(1, static_cast<int>(std::ceil(T / s.sim_.dt - 1e-9)));
    dt = T / motion_steps;
    grid_samples = 2 * motion_steps + 1;
    // The settle phase runs at the motion's step: a very short reference makes it long.
    const ControllerParams& c = s.controller_;
    const double settle_steps = std::ceil(c.max_settle_time / dt - 1e-9);
    if (!(settle_steps + motion_steps <= 1e8))
      throw Error("EdgeSimulator::simulate: a reference of " + std::to_string(T) +
                  " s with controller.max_settle_time " + std::to_string(c.max_settle_time) +
                  " s needs more than 10^8 steps of " + std::to_string(dt) + " s");
    max_steps = motion_steps + static_cast<int>(settle_steps);
    inductance_ff = !quasi && c.inductance_feedforward && grid_samples > 1;
    reserveGrid(ws, n, grid_samples);
    if (trace) trace->clear(n);
  }

  static void reserveGrid(EdgeWorkspace& ws, int n, int samples) {
    const auto size = static_cast<size_t>(samples) * static_cast<size_t>(n);
    if (ws.grid_q.size() >= size) return;
    ws.grid_q.resize(size);
    ws.grid_qd.resize(size);
    ws.grid_v.resize(size);
    ws.grid_iff.resize(size);
  }

  /// At most `units` more work; true when done.
  bool advance(std::int64_t units) {
    std::int64_t left = units;
    while (phase != Phase::Done && left > 0) {
      --left;
      ++work;
      switch (phase) {
        case Phase::Grid:
          gridSample(cursor++);
          if (cursor == grid_samples) {
            phase = Phase::Voltage;
            cursor = 0;
          }
          break;
        case Phase::Voltage:
          for (int m = 0; m < kVoltageSamplesPerUnit && cursor < grid_samples; ++m)
            voltageSample(cursor++);
          if (cursor == grid_samples) phase = Phase::Start;
          break;
        case Phase::Start:
          startState();
          phase = Phase::Integrate;
          break;
        case Phase::Integrate:
          if (step()) finish();
          break;
        case Phase::Done:
          break;
      }
    }
    return phase == Phase::Done;
  }

  /// Reference and feedforward current at t_k = k·dt/2.
  void gridSample(int s) {
    ref.evaluate(0.5 * dt * s, ws.q_ref, ws.qd_ref, ws.qdd_ref);
    inverseDynamics(sim.model(), ws.dyn, ws.q_ref, ws.qd_ref, ws.qdd_ref, ws.tau);
    const auto off = static_cast<size_t>(s) * static_cast<size_t>(n);
    for (int j = 0; j < n; ++j) {
      ws.grid_q[off + static_cast<size_t>(j)] = ws.q_ref[j];
      ws.grid_qd[off + static_cast<size_t>(j)] = ws.qd_ref[j];
      ws.grid_iff[off + static_cast<size_t>(j)] = ws.tau[j] / sim.nkt_[j];
    }
  }

  /// Feedforward voltage of sample s (the inductance term by central differences).
  void voltageSample(int s) {
    const auto off = static_cast<size_t>(s) * static_cast<size_t>(n);
    for (int j = 0; j < n; ++j) {
      const MotorParams& m = sim.motors_[static_cast<size_t>(j)];
      const auto idx = off + static_cast<size_t>(j);
      double v = m.resistance * ws.grid_iff[idx] + sim.ken_[j] * ws.grid_qd[idx];
      if (inductance_ff) {
        const int lo = std::max(s - 1, 0), hi = std::min(s + 1, grid_samples - 1);
        const auto ilo = static_cast<size_t>(lo) * static_cast<size_t>(n) + static_cast<size_t>(j);
        const auto ihi = static_cast<size_t>(hi) * static_cast<size_t>(n) + static_cast<size_t>(j);
        v += m.inductance * (ws.grid_iff[ihi] - ws.grid_iff[ilo]) / (0.5 * dt * (hi - lo));
      }
      ws.grid_v[idx] = v;
    }
  }

  /// Holding voltage at the end, PD gains from the bandwidth and the diagonal of D(q0) (rotor
  /// inertia included), and the initial state: on the reference at t = 0 (at rest for an
  /// edge), motors already energized with the feedforward current there.
  void startState() {
    const auto last = static_cast<size_t>(grid_samples - 1) * static_cast<size_t>(n);
    for (int j = 0; j < n; ++j)
      ws.hold_v[j] = sim.motors_[static_cast<size_t>(j)].resistance *
                     ws.grid_iff[last + static_cast<size_t>(j)];
    ref.evaluate(T, ws.q_goal, ws.qdd_ref, ws.qdd_ref);
    ref.evaluate(0.0, ws.q_ref, ws.qd_ref, ws.qdd_ref);
    massMatrix(sim.model(), ws.dyn, ws.q_ref, ws.M, true);
    for (int j = 0; j < n; ++j) {
      ws.kp[j] = ws.M(j, j) * sim.omega_[j] * sim.omega_[j];
      ws.kd[j] = 2.0 * sim.controller_.damping_ratio * sim.omega_[j] * ws.M(j, j);
    }
    Eigen::VectorXd& x = ws.x;
    x.setZero();
    x.segment(0, n) = ws.q_ref;
    x.segment(n, n) = ws.qd_ref;
    if (!quasi)
      for (int j = 0; j < n; ++j) x[2 * n + j] = ws.grid_iff[static_cast<size_t>(j)];
  }

  /// One RK4 step and its checks; true when the run ends (settled or failed).
  bool step() {
    auto f = [this](double t, const Eigen::VectorXd& xs, Eigen::VectorXd& dx) {
      derivative(t, xs, dx);
    };
    Eigen::VectorXd& x = ws.x;
    base_index = 2 * k;
    base_time = k * dt;
    first_stage = true;
    rk4Step(f, k * dt, dt, x, ws.rk);
    ++k;
    if (!x.allFinite()) {
      status = EdgeStatus::NonFinite;
      return true;
    }
    if (limit_status != EdgeStatus::Ok) {
      status = limit_status;
      return true;
    }
    const ControllerParams& c = sim.controller_;
    const RobotModel& model = sim.model();
    bool diverged = max_error > c.divergence_error;
    for (int j = 0; j < n && !diverged; ++j)
      diverged = std::abs(x[n + j]) > 10.0 * model.joint(j).limits.velocity + 1.0;
    if (diverged) {
      status = EdgeStatus::Diverged;
      return true;
    }
    if (k < motion_steps) return false;
    bool settled = true;
    for (int j = 0; j < n && settled; ++j)
      settled = std::abs(x[j] - ws.q_goal[j]) < c.position_tolerance &&
                std::abs(x[n + j]) < c.velocity_tolerance;
    if (settled) return true;
    if (k >= max_steps) {
      status = EdgeStatus::SettleTimeout;
      return true;
    }
    return false;
  }

  /// Controls at the final state (current in quasi-static mode, last trace sample).
  void finish() {
    base_index = 2 * k;
    base_time = k * dt;
    first_stage = trace != nullptr;
    if (trace) {
      derivative(k * dt, ws.x, ws.rk.k1);
    } else {
      controls(2 * k, ws.x);
    }
    phase = Phase::Done;
  }

  void result(EdgeResult& res) const {
    const Eigen::VectorXd& x = ws.x;
    res.status = status;
    res.motion_duration = T;
    res.steps = k;
    res.duration = k * dt;
    res.peak_current = peak_current;
    res.max_tracking_error = max_error;
    res.saturated = saturated;
    res.initial_current.resize(n);
    for (int j = 0; j < n; ++j) res.initial_current[j] = ws.grid_iff[static_cast<size_t>(j)];
    res.joint_energy = x.segment(3 * n, n);
    res.copper_loss = x.segment(4 * n, n);
    res.friction_loss = x.segment(5 * n, n);
    res.final_q = x.segment(0, n);
    res.final_qd = x.segment(n, n);
    res.final_current = ws.cur;
    res.energy =
        status == EdgeStatus::Ok ? res.joint_energy.sum() : std::numeric_limits<double>::infinity();
  }

  /// Voltage law and current at grid index `i` for state x: fills ws.v and ws.cur.
  void controls(int i, const Eigen::VectorXd& x) {
    const auto off = static_cast<size_t>(std::min(i, grid_samples - 1)) * static_cast<size_t>(n);
    const double* qr = ws.grid_q.data() + off;
    const double* qdr = ws.grid_qd.data() + off;  // beyond the grid: zero, the reference stopped
    const double* iff = ws.grid_iff.data() + off;
    const double* vff = i < grid_samples ? ws.grid_v.data() + off : ws.hold_v.data();
    const ControllerParams& c = sim.controller_;
    for (int j = 0; j < n; ++j) {
      const MotorParams& m = sim.motors_[static_cast<size_t>(j)];
      const double e = qr[j] - x[j];
      const double ed = qdr[j] - x[n + j];
      double V = c.thesis_kp * e;
      if (c.law == ControlLaw::FeedforwardPD) {
        const double tau_fb = ws.kp[j] * e + ws.kd[j] * ed;
        V = vff[j] + sim.volts_per_torque_[j] * tau_fb;
        if (!quasi)  // inner current loop on the commanded current
          V += sim.kc_[j] * m.resistance * (iff[j] + tau_fb / sim.nkt_[j] - x[2 * n + j]);
      }
      if (m.voltage_limit && std::abs(V) > *m.voltage_limit) {
        V = std::copysign(*m.voltage_limit, V);
        saturated = true;
      }
      ws.v[j] = V;
      ws.cur[j] = quasi ? (V - sim.ken_[j] * x[n + j]) / m.resistance : x[2 * n + j];
      if (first_stage) max_error = std::max(max_error, std::abs(e));
    }
  }

  void derivative(double t, const Eigen::VectorXd& x, Eigen::VectorXd& dx) {
    const int i = base_index + static_cast<int>(std::lround((t - base_time) * 2.0 / dt));
    controls(i, x);
    const double eps = sim.model_->spec().coulomb_epsilon;
    const double eta = sim.sim_.regeneration ? sim.sim_.regeneration_efficiency : 0.0;
    for (int j = 0; j < n; ++j) {
      const MotorParams& m = sim.motors_[static_cast<size_t>(j)];
      const double cur = ws.cur[j];
      const double qd = x[n + j];
      ws.tau[j] = motorJointTorque(m, cur);
      dx[2 * n + j] = quasi ? 0.0 : motorCurrentRate(m, ws.v[j], cur, qd);
      const double p = ws.v[j] * cur;
      dx[3 * n + j] = p >= 0.0 ? p : eta * p;
      dx[4 * n + j] = m.resistance * cur * cur;
      dx[5 * n + j] = sim.plant_viscous_[j] * qd * qd +
                      sim.plant_coulomb_[j] * qd * detail::tanhOneExp(qd / eps);
    }
    if (first_stage) {
      for (int j = 0; j < n; ++j) {
        const double ai = std::abs(ws.cur[j]);
        peak_current = std::max(peak_current, ai);
        const MotorParams& m = sim.motors_[static_cast<size_t>(j)];
        if (m.current_limit && ai > *m.current_limit) limit_status = EdgeStatus::CurrentLimit;
        const auto& effort = sim.model_->joint(j).limits.effort;
        if (effort && std::abs(ws.tau[j]) > *effort && limit_status == EdgeStatus::Ok)
          limit_status = EdgeStatus::TorqueLimit;
      }
      if (trace) record(t, x);
      first_stage = false;
    }
    forwardDynamics(sim.plant(), ws.dyn, x.segment(0, n), x.segment(n, n), ws.tau, ws.qdd);
    dx.segment(0, n) = x.segment(n, n);
    dx.segment(n, n) = ws.qdd;
  }

  void record(double t, const Eigen::VectorXd& x) {
    trace->t.push_back(t);
    for (int j = 0; j < n; ++j) {
      trace->q.push_back(x[j]);
      trace->qd.push_back(x[n + j]);
      trace->current.push_back(ws.cur[j]);
      trace->voltage.push_back(ws.v[j]);
      trace->energy.push_back(x[3 * n + j]);
    }
  }
};

const JointReference& EdgeSimulator::edgeReference(EdgeWorkspace& ws,
                                                   const Eigen::Ref<const Eigen::VectorXd>& q0,
                                                   const Eigen::Ref<const Eigen::VectorXd>& q1,
                                                   const char* who) const {
  const RobotModel& model = *model_;
  // The message is built only for a wrong size: this runs per edge, allocation-free.
  if (q0.size() != model.dof()) checkSize(model, q0.size(), (std::string(who) + ": q0").c_str());
  if (q1.size() != model.dof()) checkSize(model, q1.size(), (std::string(who) + ": q1").c_str());
  ws.profile.reset(q0, q1, quinticDuration(model, q0, q1, controller_.min_duration));
  return ws.profile;
}

EdgeResult EdgeSimulator::simulate(EdgeWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q0,
                                   const Eigen::Ref<const Eigen::VectorXd>& q1,
                                   EdgeTrace* trace) const {
  return simulate(ws, edgeReference(ws, q0, q1, "EdgeSimulator::simulate"), trace);
}

EdgeResult EdgeSimulator::simulate(EdgeWorkspace& ws, const JointReference& ref,
                                   EdgeTrace* trace) const {
  Run run(*this, ws, trace, ref);
  (void)run.advance(std::numeric_limits<std::int64_t>::max());
  EdgeResult res;
  run.result(res);
  return res;
}

// --- EdgeRun --------------------------------------------------------------------------------

struct EdgeRun::Impl {
  const EdgeSimulator& sim;
  EdgeWorkspace& ws;
  std::optional<EdgeSimulator::Run> run;
};

EdgeRun::EdgeRun(const EdgeSimulator& sim, EdgeWorkspace& ws)
    : impl_(std::make_unique<Impl>(Impl{sim, ws, std::nullopt})) {}

EdgeRun::~EdgeRun() = default;

void EdgeRun::start(const Eigen::Ref<const Eigen::VectorXd>& q0,
                    const Eigen::Ref<const Eigen::VectorXd>& q1) {
  Impl& m = *impl_;
  m.run.reset();
  m.run.emplace(m.sim, m.ws, nullptr, m.sim.edgeReference(m.ws, q0, q1, "EdgeRun::start"));
}

bool EdgeRun::advance(std::int64_t units) noexcept {
  return impl_->run && impl_->run->advance(units);
}

bool EdgeRun::active() const noexcept {
  return impl_->run && impl_->run->phase != EdgeSimulator::Run::Phase::Done;
}

bool EdgeRun::done() const noexcept {
  return impl_->run && impl_->run->phase == EdgeSimulator::Run::Phase::Done;
}

void EdgeRun::result(EdgeResult& out) const {
  if (!done()) throw Error("EdgeRun::result: the run has not finished");
  impl_->run->result(out);
}

void EdgeRun::cancel() noexcept {
  impl_->run.reset();
}

void EdgeRun::reserve(double duration) {
  const double steps = std::ceil(duration / impl_->sim.simulation().dt - 1e-9);
  if (!(steps >= 1.0 && steps <= 1e8)) return;
  EdgeSimulator::Run::reserveGrid(impl_->ws, impl_->sim.model().dof(),
                                  2 * static_cast<int>(steps) + 1);
}

std::int64_t EdgeRun::work() const noexcept {
  return impl_->run ? impl_->run->work : 0;
}

}  // namespace armplan
