// configure() of the solver that JointController and the firmware run (float32, T = 20; the rest of it is
// instantiated in mpc_solver_float20.cpp at -O2). Start-up code: built like the rest of the firmware image, for
// size, where -O2 made it 3 KB (the image must fit 96 KiB).
#include "softjoint/control/mpc/mpc_solver_configure.hpp"

namespace softjoint::control::mpc {

template ConfigStatus MpcSolverCore<float, 20>::configure(const model::DiscreteModel<double>&, const MpcWeights&,
                                                          const MpcLimits&, const MpcSettings&);
template bool MpcSolverCore<float, 20>::invert_packed_in_place();
template ConfigStatus MpcSolver<float, 20, float>::configure(const model::DiscreteModel<double>&,
                                                             const MpcWeights&, const MpcLimits&,
                                                             const MpcSettings&);

}  // namespace softjoint::control::mpc
