#pragma once
// Pressure loop: one PID per bladder, run at 1 kHz, turning a desired pressure (kPa gauge) into a valve
// command u in [-1, 1] (positive fills, negative vents, 0 closed centre; see PLANT.md).
//
// Header-only and templated on Scalar so that the firmware runs it in single precision (the Cortex-M4F FPU
// has no double) and the host tests can compare float against double.
//
// Discrete law, at step k with error e[k] = setpoint[k] - measured[k]:
//   D[k] = (T_f D[k-1] - K_d (y[k] - y[k-1])) / (T_f + dt)      derivative of the MEASUREMENT y, first-order
//                                                               filtered (backward Euler of K_d s / (T_f s +
//                                                               1)); D[k] = 0 on the first step after a reset
//   v[k] = K_p e[k] + I[k] + D[k] + feedforward                 unsaturated command
//   u[k] = clamp(v[k], output_min, output_max)                  the command handed to the valve
//   I[k+1] = I[k] + K_i e[k] dt, skipped when v[k] is at or past a limit and the increment pushes further
//                                                               (forward Euler, conditional integration)
//
// Why derivative on the measurement: a setpoint step (the MPC moves P_D every 3.3 ms) then gives no
// derivative kick; only the plant's own motion is damped.
//
// Why conditional integration (clamping) rather than back-calculation for anti-windup: the valve saturates
// for long stretches whenever the MPC asks for a pressure the supply cannot reach (25 psig supply, bladder at
// 20 psig is subsonic) or a vent the exhaust cannot deliver near 0 psig. Conditional integration freezes the
// integral exactly while the loop is saturated and pushing further, needs no extra tuning constant
// (back-calculation needs a tracking time constant T_t that interacts with K_i and the valve's dynamics), and
// its behaviour can be stated and tested exactly: the integral never moves in the saturating direction while
// saturated. The integral still unwinds immediately when the error changes sign.
//
// Why forward Euler for the integral: u[k] does not depend on K_i e[k] dt, so pid_reset_to_output() can make
// the next command equal a given value for any dt (bumpless hand-over from a supervisor or manual command).
//
// Bad input is data: a NaN/infinite setpoint, measurement or feed-forward, or a dt that is not a positive
// finite number, is refused. The state is left untouched and the LAST command is held and returned (the valve
// does not jump on a single corrupt sample); the refusal is counted in PidState so that a supervisor can act
// on a persistent fault (for example close the valve after N consecutive refusals).

#include <cmath>
#include <cstdint>

namespace softjoint::control {

template <typename Scalar>
struct PidParams {
  Scalar kp_per_kPa = Scalar(0);           // K_p: command per kPa of error
  Scalar ki_per_kPa_s = Scalar(0);         // K_i: command per (kPa s) of integrated error
  Scalar kd_s_per_kPa = Scalar(0);         // K_d: command per (kPa/s) of measured pressure rate
  Scalar derivative_filter_s = Scalar(0);  // T_f: time constant of the derivative's first-order filter, >= 0
  Scalar output_min = Scalar(-1);          // command limits, inside the valve range [-1, 1]
  Scalar output_max = Scalar(1);
};

enum class PidParamsStatus {
  kOk,
  kNonFinite,
  kNegativeGain,  // all gains >= 0: a positive command raises the pressure
  kNegativeFilterTime,
  kEmptyOutputRange,         // output_min must be < output_max
  kOutputOutsideValveRange,  // limits must lie within [-1, 1]
};

enum class PidStepStatus {
  kOk,
  kRejectedNonFiniteInput,  // setpoint, measurement or feed-forward is NaN or infinite
  kRejectedBadTimeStep,     // dt is not a positive finite number
};

const char* to_string(PidParamsStatus status);
const char* to_string(PidStepStatus status);

template <typename Scalar>
struct PidState {
  Scalar integral = Scalar(0);               // I[k], in command units (K_i already applied)
  Scalar derivative = Scalar(0);             // D[k-1], in command units
  Scalar previous_measured_kPa = Scalar(0);  // y[k-1]
  Scalar output = Scalar(0);                 // last command handed out; held when a sample is refused
  bool has_previous = false;                 // false after pid_reset(): the next step has no derivative
  PidStepStatus last_status = PidStepStatus::kOk;
  std::uint32_t rejected_samples = 0;        // total refusals since construction or pid_reset()
  std::uint32_t consecutive_rejections = 0;  // refusals since the last accepted sample
};

template <typename Scalar>
PidParamsStatus validate(const PidParams<Scalar>& p) {
  using std::isfinite;
  if (!isfinite(p.kp_per_kPa) || !isfinite(p.ki_per_kPa_s) || !isfinite(p.kd_s_per_kPa) ||
      !isfinite(p.derivative_filter_s) || !isfinite(p.output_min) || !isfinite(p.output_max)) {
    return PidParamsStatus::kNonFinite;
  }
  if (p.kp_per_kPa < Scalar(0) || p.ki_per_kPa_s < Scalar(0) || p.kd_s_per_kPa < Scalar(0)) {
    return PidParamsStatus::kNegativeGain;
  }
  if (p.derivative_filter_s < Scalar(0)) return PidParamsStatus::kNegativeFilterTime;
  if (!(p.output_min < p.output_max)) return PidParamsStatus::kEmptyOutputRange;
  if (p.output_min < Scalar(-1) || p.output_max > Scalar(1)) return PidParamsStatus::kOutputOutsideValveRange;
  return PidParamsStatus::kOk;
}

// Back to rest: zero integral and derivative, command 0 (valve closed), counters cleared.
template <typename Scalar>
void pid_reset(PidState<Scalar>* state) {
  *state = PidState<Scalar>{};
}

// Bumpless reset: afterwards, pid_step(setpoint_kPa, measured_kPa, dt, feedforward) with these same values
// returns `output` (clamped to the limits) for any dt, up to rounding. The derivative restarts from
// measured_kPa; the refusal counters are cleared as by pid_reset().
template <typename Scalar>
void pid_reset_to_output(PidState<Scalar>* state, const PidParams<Scalar>& p, Scalar output,
                         Scalar setpoint_kPa, Scalar measured_kPa, Scalar feedforward = Scalar(0)) {
  pid_reset(state);
  const Scalar held = output < p.output_min ? p.output_min : (output > p.output_max ? p.output_max : output);
  state->integral = held - (p.kp_per_kPa * (setpoint_kPa - measured_kPa) + feedforward);
  state->previous_measured_kPa = measured_kPa;
  state->has_previous = true;
  state->output = held;
}

// One control period. `p` must have passed validate(). Returns the valve command u[k].
template <typename Scalar>
Scalar pid_step(PidState<Scalar>* state, const PidParams<Scalar>& p, Scalar setpoint_kPa, Scalar measured_kPa,
                Scalar dt_s, Scalar feedforward = Scalar(0)) {
  using std::isfinite;
  PidStepStatus refusal = PidStepStatus::kOk;
  if (!isfinite(dt_s) || !(dt_s > Scalar(0))) {
    refusal = PidStepStatus::kRejectedBadTimeStep;
  } else if (!isfinite(setpoint_kPa) || !isfinite(measured_kPa) || !isfinite(feedforward)) {
    refusal = PidStepStatus::kRejectedNonFiniteInput;
  }
  if (refusal != PidStepStatus::kOk) {
    state->last_status = refusal;
    ++state->rejected_samples;
    ++state->consecutive_rejections;
    return state->output;
  }

  const Scalar error = setpoint_kPa - measured_kPa;
  Scalar derivative = Scalar(0);
  if (state->has_previous) {
    derivative = (p.derivative_filter_s * state->derivative -
                  p.kd_s_per_kPa * (measured_kPa - state->previous_measured_kPa)) /
                 (p.derivative_filter_s + dt_s);
  }
  const Scalar unsaturated = state->integral + (p.kp_per_kPa * error + feedforward) + derivative;
  Scalar command = unsaturated;
  if (command > p.output_max) command = p.output_max;
  if (command < p.output_min) command = p.output_min;

  const Scalar increment = p.ki_per_kPa_s * error * dt_s;
  const bool pushing_past_max = unsaturated >= p.output_max && increment > Scalar(0);
  const bool pushing_past_min = unsaturated <= p.output_min && increment < Scalar(0);
  if (!pushing_past_max && !pushing_past_min) state->integral += increment;

  state->derivative = derivative;
  state->previous_measured_kPa = measured_kPa;
  state->has_previous = true;
  state->output = command;
  state->last_status = PidStepStatus::kOk;
  state->consecutive_rejections = 0;
  return command;
}

// Thin owner of validated parameters and the state, for callers that want one object per bladder.
template <typename Scalar>
class PressurePid {
 public:
  // Keeps the previous parameters (zero gains by default) if `params` is invalid. The state is not touched,
  // so gains can be changed on the fly; the integral is stored in command units, so a new K_i does not
  // bump the command (a new K_p does, by the change of K_p times the current error).
  PidParamsStatus configure(const PidParams<Scalar>& params) {
    const PidParamsStatus status = validate(params);
    if (status == PidParamsStatus::kOk) params_ = params;
    return status;
  }
  Scalar step(Scalar setpoint_kPa, Scalar measured_kPa, Scalar dt_s, Scalar feedforward = Scalar(0)) {
    return pid_step(&state_, params_, setpoint_kPa, measured_kPa, dt_s, feedforward);
  }
  // A step that may not fill: the bladder is at its pressure limit, so the command's upper limit is 0 (valve
  // closed) for this step, and the conditional integration freezes the integral against it (no windup to
  // release once the pressure is below the limit again). A configured output_min above 0 still holds.
  Scalar step_without_filling(Scalar setpoint_kPa, Scalar measured_kPa, Scalar dt_s, Scalar feedforward = Scalar(0)) {
    PidParams<Scalar> p = params_;
    if (p.output_max > Scalar(0)) p.output_max = p.output_min > Scalar(0) ? p.output_min : Scalar(0);
    return pid_step(&state_, p, setpoint_kPa, measured_kPa, dt_s, feedforward);
  }
  void reset() { pid_reset(&state_); }
  void reset_to_output(Scalar output, Scalar setpoint_kPa, Scalar measured_kPa,
                       Scalar feedforward = Scalar(0)) {
    pid_reset_to_output(&state_, params_, output, setpoint_kPa, measured_kPa, feedforward);
  }
  const PidParams<Scalar>& params() const { return params_; }
  const PidState<Scalar>& state() const { return state_; }

 private:
  PidParams<Scalar> params_{};
  PidState<Scalar> state_{};
};

}  // namespace softjoint::control
