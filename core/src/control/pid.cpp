#include "softjoint/control/pid.hpp"

namespace softjoint::control {

const char* to_string(PidParamsStatus status) {
  switch (status) {
    case PidParamsStatus::kOk:
      return "ok";
    case PidParamsStatus::kNonFinite:
      return "a PID parameter is NaN or infinite";
    case PidParamsStatus::kNegativeGain:
      return "PID gains kp, ki, kd must be >= 0";
    case PidParamsStatus::kNegativeFilterTime:
      return "derivative filter time constant must be >= 0 s";
    case PidParamsStatus::kEmptyOutputRange:
      return "output_min must be < output_max";
    case PidParamsStatus::kOutputOutsideValveRange:
      return "output limits must lie within the valve range [-1, 1]";
  }
  return "unknown";
}

const char* to_string(PidStepStatus status) {
  switch (status) {
    case PidStepStatus::kOk:
      return "ok";
    case PidStepStatus::kRejectedNonFiniteInput:
      return "setpoint, measurement or feed-forward is not finite";
    case PidStepStatus::kRejectedBadTimeStep:
      return "dt must be a positive finite number of seconds";
  }
  return "unknown";
}

// Compile both precisions here so that every build (host and firmware, with the project's warnings) checks
// the templates even before another module uses them.
template class PressurePid<float>;
template class PressurePid<double>;

}  // namespace softjoint::control
