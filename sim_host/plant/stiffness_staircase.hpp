#pragma once
// The torque staircase that measures the joint's stiffness, shared by tools/sysid (which identifies K(P_S) with
// it) and the stiffness experiment (which checks a commanded stiffness with it), so that both measure the same
// thing: the local slope d tau / d theta on one branch of the hysteresis.
//
// The hysteresis (PLANT.md: Bouc-Wen, T_h = T_h0 + c_h (p_0 + p_1), 1-2.7 N m) makes the joint much stiffer for
// the first torque change after a reversal, until the branch has switched, which takes a torque change of about
// 2 T_h. So: descend to a preload, then climb; the first levels after the preload complete the switch and are
// not used; the slope is fitted to the small increments after them. The band between the branches is measured
// on its own, at the middle measured level, after going above the staircase and coming back down.

#include <cstddef>
#include <optional>
#include <vector>

namespace softjoint::sim {

struct StiffnessStaircase {
  double preload_Nm = -6.0;                             // reached from 0 N m, descending
  std::vector<double> switch_levels_Nm = {-3.0, 0.0};   // climbing: the branch switches here (not fitted)
  std::vector<double> measure_levels_Nm = {1.0, 1.5, 2.0, 2.5, 3.0};  // small increments on the rising branch
  double overshoot_Nm = 6.0;                            // then above, and back down to the middle level
  double hold_s = 1.5;                                  // per level; the angle is the mean of its last 0.5 s
  double average_s = 0.5;

  double middle_level_Nm() const { return measure_levels_Nm[measure_levels_Nm.size() / 2]; }
};

// K = 1 / (least-squares slope of theta against tau) over the measured levels, N m/rad; nullopt if the angle
// does not rise with the torque.
inline std::optional<double> staircase_stiffness(const std::vector<double>& torque_Nm,
                                                 const std::vector<double>& theta_rad) {
  const std::size_t n = torque_Nm.size();
  if (n < 2 || theta_rad.size() != n) return std::nullopt;
  double mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < n; ++i) mx += torque_Nm[i], my += theta_rad[i];
  mx /= static_cast<double>(n), my /= static_cast<double>(n);
  double sxx = 0.0, sxy = 0.0;
  for (std::size_t i = 0; i < n; ++i) sxx += (torque_Nm[i] - mx) * (torque_Nm[i] - mx), sxy += (torque_Nm[i] - mx) * (theta_rad[i] - my);
  if (!(sxx > 0.0) || !(sxy > 0.0)) return std::nullopt;
  return sxx / sxy;
}

}  // namespace softjoint::sim
