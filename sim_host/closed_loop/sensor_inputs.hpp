#pragma once
// What the controller sees of the plant's sensors in one tick. Shared by the in-process loop and the bus nodes
// so that both hand the controller exactly the same inputs.
//
// The plant publishes a new sample every sensor period (1 ms) and flags dropouts as invalid; the controller's
// "fresh" means "a usable sample arrived since the last tick". A pressure sample is fresh only if both channels
// are valid (the controller takes both bladders together); the IMU only if gyro and accelerometer are valid.
// Values are copied even when not fresh: the controller ignores them then.

#include <cstdint>

#include "plant.hpp"
#include "softjoint/joint/joint_controller.hpp"

namespace softjoint::closed_loop {

inline joint::TickInputs make_tick_inputs(const sim::PlantSensors& sensors, uint64_t now_us) {
  joint::TickInputs in;
  in.now_us = now_us;
  in.pressure_fresh = sensors.pressure_valid[0] && sensors.pressure_valid[1];
  in.pressure_kPa[0] = sensors.pressure_kPa[0];
  in.pressure_kPa[1] = sensors.pressure_kPa[1];
  in.imu_fresh = sensors.gyro_valid && sensors.accel_valid;
  in.imu = sensors.imu;
  return in;
}

}  // namespace softjoint::closed_loop
