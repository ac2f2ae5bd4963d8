#pragma once
// The identification rig: the plant, a 1 kHz PID pressure loop per bladder (core/control/pid.hpp, the same
// loop the firmware runs) and a recorder. It sees the joint only through the plant's SENSORS (pressure
// sensors, IMU) plus what a lab would control: the desired pressures and a known external torque (weights).

#include <vector>

#include "plant.hpp"
#include "softjoint/control/pid.hpp"

namespace softjoint::sysid {

struct RigSample {
  double t_s;
  double pd_kPa[2];   // desired pressures handed to the PID loops
  double p_kPa[2];    // measured pressures
  double gyro_rad_per_s;
  double accel_angle_rad;  // atan2(-f_x, f_y): the angle at rest
  double torque_Nm;   // applied external torque
};

class Rig {
 public:
  Rig(const sim::PlantParams& plant_params, uint64_t seed, const control::PidParams<double>& pid);

  void set_desired_kPa(double pd0, double pd1);
  void set_external_torque_Nm(double torque_Nm);
  // Vents both bladders open loop (valves at -1) for duration_s, then hands back to the PID loops.
  void drain(double duration_s, std::vector<RigSample>* log);
  // Runs the closed pressure loops at 1 kHz for duration_s, appending one sample per period to *log.
  void run(double duration_s, std::vector<RigSample>* log);

  double time_s() const { return plant_.time_s(); }
  // For checks against ground truth in tests only; the identification itself never looks at it.
  const sim::Plant& plant() const { return plant_; }

 private:
  RigSample record(const sim::PlantSensors& s) const;

  sim::Plant plant_;
  control::PressurePid<double> pid_[2];
  double pd_kPa_[2] = {0.0, 0.0};
  double torque_Nm_ = 0.0;
};

inline constexpr double kRigPeriod_s = 1e-3;

}  // namespace softjoint::sysid
