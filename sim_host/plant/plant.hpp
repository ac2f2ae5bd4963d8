#pragma once
// The reference plant of PLANT.md: two proportional spool valves (2nd-order spool, deadband, ISO 6358 flow
// with choking), two polytropic bladders whose volume changes with the angle, the joint (nonlinear pneumatic
// torque, elastic + cubic spring, end stop, Bouc-Wen hysteresis, gravity, external torque), two pressure
// sensors and an IMU on the link.
//
// Integration: classical RK4 with the fixed substep of the parameter file; faults and inputs are held over a
// substep. Sensors are sampled every sensor_period_s from the state at that instant, corrupted, and published
// after their delay. Deterministic: the same params, seed and call sequence give bit-identical outputs.
// Units: SI inside (Pa, m^3, rad); the sensors output the core's units (kPa gauge, rad/s, m/s^2) in float.

#include <array>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "faults.hpp"
#include "plant_params.hpp"
#include "rng.hpp"
#include "softjoint/estimation/imu_sample.hpp"

namespace softjoint::sim {

struct PlantSensors {
  double time_s = 0.0;                           // when the pressures were measured (before their delay)
  double imu_time_s = 0.0;                       // when the IMU values were measured
  std::array<float, 2> pressure_kPa{};           // gauge
  std::array<bool, 2> pressure_valid{};          // false during a dropout (value then held)
  estimation::ImuSample imu;
  bool gyro_valid = false;
  bool accel_valid = false;
};

struct PlantTruth {
  double time_s = 0.0;
  double theta_rad = 0.0;
  double thetadot_rad_per_s = 0.0;
  double thetaddot_rad_per_s2 = 0.0;
  std::array<double, 2> pressure_Pa{};           // gauge
  std::array<double, 2> air_mass_kg{};           // integral of the net mass flow (conservation checks)
  std::array<double, 2> volume_m3{};             // V_i including dead volume and compliance
  std::array<double, 2> spool{};                 // spool positions in [-1, 1]
  std::array<double, 2> mass_flow_in_kg_per_s{}; // from the supply (negative: back into the supply)
  std::array<double, 2> mass_flow_out_kg_per_s{};// to the exhaust: vent + leak + fault leaks
  double bouc_wen_z = 0.0;                       // hysteresis state in [-1, 1]
  double pneumatic_torque_Nm = 0.0;
  double hysteresis_torque_Nm = 0.0;             // T_h z
  double end_stop_torque_Nm = 0.0;               // tau_limit
  double external_torque_Nm = 0.0;               // set value + active torque pulses
  double supply_pressure_Pa = 0.0;               // gauge, after a supply-drop fault
  double gyro_bias_rad_per_s = 0.0;              // the IMU's true bias (incl. a bias-step fault)
};

class Plant {
 public:
  // params must have passed validate_plant_params(); the seed fixes the sensor offsets, biases and noise.
  Plant(const PlantParams& params, uint64_t seed);

  // Valve commands, each clamped to [-1, 1]; positive fills, negative vents, 0 closes.
  void set_valve_commands(float u0, float u1);
  void set_external_torque_Nm(double torque_Nm);
  // False (with a reason) if the fault is invalid; faults may be added at any time.
  bool add_fault(const FaultEvent& fault, std::string* error);

  // Test and analysis hook: an ideal pressure source holds bladder `channel` at gauge_Pa exactly (valve and
  // gas dynamics of that bladder bypassed) until clear_ideal_pressure(). The controller never uses this;
  // it lets the static checks of PLANT.md be made at exact pressures, free of any pressure loop.
  void set_ideal_pressure(int channel, double gauge_Pa);
  void clear_ideal_pressure(int channel);

  // Integrates dt_s forward in round(dt_s / substep_s) equal substeps (at least one).
  void advance(double dt_s);

  // The newest sensor values whose delay has elapsed (all zero and invalid before the first one).
  PlantSensors sample() const { return published_; }
  PlantTruth truth() const;

  double time_s() const { return time_s_; }
  const PlantParams& params() const { return p_; }

  // Static analysis helpers (no state change): the pneumatic torque and the bladder volume / dV/dtheta.
  double pneumatic_torque_Nm(double theta_rad, double p0_gauge_Pa, double p1_gauge_Pa) const;
  double bladder_volume_m3(int i, double theta_rad, double p_gauge_Pa) const;
  double bladder_dvolume_m3_per_rad(int i, double theta_rad) const;

 private:
  // State: spool0, spooldot0, spool1, spooldot1, P0_abs, P1_abs, theta, omega, z, mass0, mass1.
  static constexpr int kN = 11;
  using State = std::array<double, kN>;
  struct Inputs {
    std::array<double, 2> command;
    std::array<bool, 2> stuck;
    std::array<double, 2> stuck_position;
    std::array<double, 2> extra_vent_C;
    double supply_abs_Pa;
    double external_torque_Nm;
  };
  struct Derived {
    std::array<double, 2> mdot_in;
    std::array<double, 2> mdot_out;
    std::array<double, 2> volume;
    double tau_p;
    double tau_h;
    double tau_stop;
    double accel;
  };

  Inputs inputs_at(double t_s) const;
  State derivative(const State& x, const Inputs& in, Derived* d) const;
  void substep(double h);
  void measure();
  double sensor_fault_offset(int channel, double t_s) const;

  PlantParams p_;
  Rng rng_;
  State x_{};
  double time_s_ = 0.0;
  std::array<double, 2> command_{};
  double external_torque_Nm_ = 0.0;
  std::vector<FaultEvent> faults_;
  std::array<bool, 2> ideal_{};
  std::array<double, 2> ideal_abs_Pa_{};

  // Sensor model state.
  std::array<double, 2> pressure_offset_Pa_{};
  double gyro_bias_rad_per_s_ = 0.0;
  std::array<double, 2> accel_bias_m_per_s2_{};
  double next_measure_s_ = 0.0;
  std::array<double, 2> held_pressure_kPa_{};    // last published value per channel, for dropout and freeze
  double held_gyro_ = 0.0;
  std::array<double, 2> held_accel_{};
  struct Pending {
    double visible_s;
    PlantSensors value;
  };
  std::deque<Pending> pressure_queue_;
  std::deque<Pending> imu_queue_;
  PlantSensors published_;
};

}  // namespace softjoint::sim
