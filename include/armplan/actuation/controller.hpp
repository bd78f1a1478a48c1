#pragma once
/// \file
/// Joint voltage law that makes the motors track the edge's reference profile, and the rule that
/// ends an edge (settle, then lock).
/// Thread safety: plain values; concurrent reads are safe, a write needs exclusive access.

#include "armplan/config.hpp"

namespace armplan {

/// Which voltage law drives the motors.
enum class ControlLaw {
  /// V = clamp(V_ff + (R/(N·K_t))·(k_p·e + k_d·ė) + K_c·R·(i_des − i), ±V_max): model
  /// feedforward V_ff = R·i_ff + K_e·N·q̇_ref (+ L·di_ff/dt), i_ff = τ_ff/(N·K_t), τ_ff = inverse
  /// dynamics of the reference (rotor inertia and friction included), PD feedback, and a
  /// proportional current loop (see ControllerParams::current_loop_time_constant).
  FeedforwardPD,
  /// The thesis's plain proportional law V = clamp(k_p·(q_ref − q), ±V_max) with k_p in [V/rad]
  /// (0.8 in Table 4.5). It has no gravity feedforward, so it cannot hold a loaded arm with weak
  /// motors: such edges end with EdgeStatus::SettleTimeout (or Diverged), never a bogus energy.
  ThesisP,
};

/// Controller and settle/lock parameters. Plain data with defaults; validated by EdgeSimulator.
///
/// The PD gains are set per joint and per edge from a closed-loop bandwidth rather than as raw
/// volts per radian: k_p,j = D_jj(q_0)·ω², k_d,j = 2ζω·D_jj(q_0) [N·m/rad, N·m·s/rad], where D
/// includes the reflected rotor inertia. The same numbers then suit a 0.3 kg wrist and a 20 kg
/// shoulder, and any motor (volts = R/(N·K_t) × torque). With the motor's electrical lag
/// τ_e = L/R the loop J τ_e s³ + J s² + k_d s + k_p is stable only for ω < 2ζ/τ_e, so ω is
/// capped at ζ/τ (half that bound) per joint when the current is simulated dynamically, where τ
/// is the electrical time constant seen by the PD loop.
///
/// A slow motor (the thesis's L/R = 0.5 s) would cap ω far below the ≈ 7 rad/s needed to hold a
/// short link upright against gravity, so, like a real servo drive, the law has an inner current
/// loop of gain K_c = max(0, (L/R)/τ_c − 1) on the measured current. It shortens the electrical
/// time constant to min(L/R, τ_c) and does nothing for fast motors (L/R <= τ_c). In the
/// quasi-static electrical model the current has no lag and the loop is off.
struct ARMPLAN_API ControllerParams {
  ControlLaw law = ControlLaw::FeedforwardPD;
  double bandwidth = 20.0;                   ///< ω [rad/s], > 0 (FeedforwardPD)
  double damping_ratio = 1.0;                ///< ζ, > 0 (FeedforwardPD)
  double current_loop_time_constant = 0.01;  ///< τ_c [s], > 0 (FeedforwardPD)
  bool inductance_feedforward = true;        ///< add L·di_ff/dt to V_ff (dynamic current only)
  double thesis_kp = 0.8;                    ///< k_p [V/rad] of ControlLaw::ThesisP, > 0
  double min_duration = 0.2;                 ///< shortest reference duration [s], > 0
  double position_tolerance = 1e-3;          ///< settle when every |q − q_goal| is below [rad|m]
  double velocity_tolerance = 1e-2;          ///< … and every |q̇| is below [rad/s|m/s]
  double max_settle_time = 2.0;              ///< settle window after the reference ends [s], >= 0
  double divergence_error = 1.0;             ///< tracking error that fails the edge [rad|m], > 0
};

}  // namespace armplan
