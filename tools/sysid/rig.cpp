#include "rig.hpp"

#include <cmath>

#include "softjoint/estimation/imu_sample.hpp"

namespace softjoint::sysid {

Rig::Rig(const sim::PlantParams& plant_params, uint64_t seed, const control::PidParams<double>& pid)
    : plant_(plant_params, seed) {
  pid_[0].configure(pid);
  pid_[1].configure(pid);
}

void Rig::set_desired_kPa(double pd0, double pd1) {
  pd_kPa_[0] = pd0;
  pd_kPa_[1] = pd1;
}

void Rig::set_external_torque_Nm(double torque_Nm) {
  torque_Nm_ = torque_Nm;
  plant_.set_external_torque_Nm(torque_Nm);
}

RigSample Rig::record(const sim::PlantSensors& s) const {
  RigSample r{};
  r.t_s = plant_.time_s();
  r.pd_kPa[0] = pd_kPa_[0];
  r.pd_kPa[1] = pd_kPa_[1];
  r.p_kPa[0] = static_cast<double>(s.pressure_kPa[0]);
  r.p_kPa[1] = static_cast<double>(s.pressure_kPa[1]);
  r.gyro_rad_per_s = static_cast<double>(s.imu.gyro_z_rad_per_s);
  r.accel_angle_rad = static_cast<double>(
      estimation::accel_angle_rad(s.imu.accel_x_m_per_s2, s.imu.accel_y_m_per_s2));
  r.torque_Nm = torque_Nm_;
  return r;
}

void Rig::drain(double duration_s, std::vector<RigSample>* log) {
  const long n = std::lround(duration_s / kRigPeriod_s);
  for (long k = 0; k < n; ++k) {
    plant_.set_valve_commands(-1.0f, -1.0f);
    plant_.advance(kRigPeriod_s);
    if (log != nullptr) log->push_back(record(plant_.sample()));
  }
  pid_[0].reset();
  pid_[1].reset();
}

void Rig::run(double duration_s, std::vector<RigSample>* log) {
  const long n = std::lround(duration_s / kRigPeriod_s);
  for (long k = 0; k < n; ++k) {
    const sim::PlantSensors s = plant_.sample();
    const double u0 = pid_[0].step(pd_kPa_[0], static_cast<double>(s.pressure_kPa[0]), kRigPeriod_s);
    const double u1 = pid_[1].step(pd_kPa_[1], static_cast<double>(s.pressure_kPa[1]), kRigPeriod_s);
    plant_.set_valve_commands(static_cast<float>(u0), static_cast<float>(u1));
    plant_.advance(kRigPeriod_s);
    if (log != nullptr) log->push_back(record(plant_.sample()));
  }
}

}  // namespace softjoint::sysid
