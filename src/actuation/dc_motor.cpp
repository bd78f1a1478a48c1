// DC motor presets and the validation of motor parameters.
#include "armplan/actuation/dc_motor.hpp"

#include <cmath>

#include "armplan/error.hpp"

namespace armplan {

MotorParams motorPreset(MotorPreset preset) {
  MotorParams m;
  switch (preset) {
    case MotorPreset::Thesis:
      return m;  // the struct defaults are Table 4.5
    case MotorPreset::Geared:
      m.resistance = 1.16;
      m.inductance = 0.33e-3;
      m.torque_constant = 0.0603;
      m.back_emf_constant = 0.0604;
      m.rotor_inertia = 1.34e-5;
      m.rotor_viscous = 1.0e-5;
      m.gear_ratio = 100.0;
      m.voltage_limit = 48.0;
      m.current_limit = 40.0;
      return m;
  }
  throw Error("motorPreset: unknown preset");
}

MotorPreset motorPresetFromName(std::string_view name) {
  if (name == "thesis") return MotorPreset::Thesis;
  if (name == "geared") return MotorPreset::Geared;
  throw Error("unknown motor preset '" + std::string(name) + "' (expected thesis or geared)");
}

void validateMotor(const MotorParams& m, const std::string& where) {
  auto positive = [&](double v, const char* field) {
    if (!std::isfinite(v) || v <= 0.0)
      throw Error(where + ": " + field + " must be finite and > 0, got " + std::to_string(v));
  };
  auto nonNegative = [&](double v, const char* field) {
    if (!std::isfinite(v) || v < 0.0)
      throw Error(where + ": " + field + " must be finite and >= 0, got " + std::to_string(v));
  };
  positive(m.resistance, "resistance");
  positive(m.inductance, "inductance");
  positive(m.torque_constant, "torque_constant");
  positive(m.back_emf_constant, "back_emf_constant");
  nonNegative(m.rotor_inertia, "rotor_inertia");
  nonNegative(m.rotor_viscous, "rotor_viscous");
  if (!std::isfinite(m.gear_ratio) || m.gear_ratio == 0.0)
    throw Error(where + ": gear_ratio must be finite and non-zero, got " +
                std::to_string(m.gear_ratio));
  if (m.voltage_limit) positive(*m.voltage_limit, "voltage_limit");
  if (m.current_limit) positive(*m.current_limit, "current_limit");
}

}  // namespace armplan
