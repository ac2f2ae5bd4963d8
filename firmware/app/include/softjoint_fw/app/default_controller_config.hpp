#pragma once
// The controller configuration compiled into the firmware: generated at build time by
// firmware/app/gen_default_config.py from the same parameter file the host controller node loads by default
// (sim_host/params/controller_tuned.ini), through the key table of sim_host/closed_loop/controller_config_file.cpp,
// so board and host start from bit-identical values (float keys are converted as the host's loader does:
// the decimal text to double, then to float).

#include <cstdint>

#include "softjoint/joint/controller_config.hpp"

namespace softjoint::fw::app {

// ControllerConfig{} with every key of the parameter file applied.
void default_controller_config(joint::ControllerConfig* config);

// A 24-bit hash (FNV-1a, folded) of the parameter file's text: the firmware_build parameter (id 50), so the bus
// says which configuration an image carries.
extern const uint32_t kDefaultConfigBuild;

}  // namespace softjoint::fw::app
