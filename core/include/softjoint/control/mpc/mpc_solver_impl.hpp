#pragma once
// Every body of the MPC solver's templates, for code that instantiates another solver than the firmware's
// (tests, benchmarks): configure() (mpc_solver_configure.hpp) and solve() (mpc_solver_solve.hpp).

#include "softjoint/control/mpc/mpc_solver_configure.hpp"
#include "softjoint/control/mpc/mpc_solver_solve.hpp"
