#pragma once
/// \file
/// Armature-controlled DC motor with a gearbox at each joint (thesis eqs. 2-17…2-20):
///   L di/dt = V − R i − K_e N q̇,   τ_joint = N K_t i,
/// rotor inertia J_m and rotor viscous friction B_m reflected to the joint as N² J_m, N² B_m.
/// Joint quantities are motor quantities divided by the gear ratio N.
/// Thread safety: plain values; concurrent reads are safe, a write needs exclusive access.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "armplan/config.hpp"

namespace armplan {

/// Parameters of one DC motor and its gearbox.
struct ARMPLAN_API MotorParams {
  double resistance = 1.0;              ///< armature resistance R [Ω], > 0
  double inductance = 0.5;              ///< armature inductance L [H], > 0
  double torque_constant = 0.01;        ///< K_t [N·m/A], > 0
  double back_emf_constant = 0.02;      ///< K_e [V·s/rad], > 0
  double rotor_inertia = 0.0;           ///< J_m [kg·m²], >= 0 (motor side)
  double rotor_viscous = 0.1;           ///< B_m [N·m·s/rad], >= 0 (motor side)
  double gear_ratio = 1.0;              ///< N = motor speed / joint speed, != 0 (sign = direction)
  std::optional<double> voltage_limit;  ///< V_max [V], > 0: the driver clamps |V| to it
  std::optional<double> current_limit;  ///< I_max [A], > 0: exceeding it fails the edge

  /// Electrical time constant L/R [s].
  [[nodiscard]] double electricalTimeConstant() const { return inductance / resistance; }
  /// Joint torque per armature current, N·K_t [N·m/A].
  [[nodiscard]] double torquePerAmp() const { return gear_ratio * torque_constant; }
  /// Back-EMF per joint speed, N·K_e [V·s/rad].
  [[nodiscard]] double voltsPerJointSpeed() const { return gear_ratio * back_emf_constant; }
};

/// Armature current rate di/dt [A/s] = (V − R·i − K_e·N·q̇)/L for voltage V [V], current i [A]
/// and joint velocity q̇ [rad/s].
[[nodiscard]] inline double motorCurrentRate(const MotorParams& m, double voltage, double current,
                                             double joint_velocity) {
  return (voltage - m.resistance * current - m.voltsPerJointSpeed() * joint_velocity) /
         m.inductance;
}

/// Joint torque [N·m] = N·K_t·i for current i [A].
[[nodiscard]] inline double motorJointTorque(const MotorParams& m, double current) {
  return m.torquePerAmp() * current;
}

/// Named motor presets.
enum class MotorPreset {
  Thesis,  ///< Table 4.5 exactly: R 1 Ω, L 0.5 H, K_t 0.01, K_e 0.02, B 0.1, J_m 0, N 1, no V_max
  Geared,  ///< brushed 48 V servo motor behind a 100:1 gearbox (Maxon RE40-class catalogue data)
};

/// The parameters of a preset.
[[nodiscard]] ARMPLAN_API MotorParams motorPreset(MotorPreset preset);

/// Preset by name ("thesis", "geared"); throws armplan::Error naming the known presets.
[[nodiscard]] ARMPLAN_API MotorPreset motorPresetFromName(std::string_view name);

/// Throws armplan::Error naming `where` (e.g. "motor 2") and the field if a parameter is
/// non-finite or out of range.
ARMPLAN_API void validateMotor(const MotorParams& motor, const std::string& where);

}  // namespace armplan
