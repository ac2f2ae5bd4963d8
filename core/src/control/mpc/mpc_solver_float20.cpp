// The one instantiation of the MPC solver that JointController and the firmware run: float32 throughout,
// T = 20. Its own translation unit so that the firmware compiles it for speed (-O2, core/CMakeLists.txt)
// while the rest of the image is built for size; mpc_solver.hpp declares it extern, so no other file can
// instantiate (and silently build at -Os) a copy. Only the members defined here are instantiated here:
// configure() is not (mpc_solver_solve.hpp leaves it out), mpc_solver_float20_configure.cpp instantiates it.
#include "softjoint/control/mpc/mpc_solver_solve.hpp"

namespace softjoint::control::mpc {

template class MpcSolverCore<float, 20>;
template class MpcSolver<float, 20, float>;

}  // namespace softjoint::control::mpc
