// softjoint_plant_checks: prints PLANT.md's nominal checks measured on the plant of a parameter file.
//   softjoint_plant_checks [--plant FILE] [--set key=value]...
#include <cstdio>
#include <string>
#include <vector>

#include "plant.hpp"
#include "plant_checks.hpp"

int main(int argc, char** argv) {
  using namespace softjoint::sim;
  std::string path = nominal_plant_params_path();
  std::vector<std::string> overrides;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--plant" && i + 1 < argc) {
      path = argv[++i];
    } else if (a == "--set" && i + 1 < argc) {
      overrides.push_back(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: softjoint_plant_checks [--plant FILE] [--set key=value]...\n");
      return 2;
    }
  }
  PlantParams p;
  std::string error;
  if (!load_plant_params(path, &p, &error) || !apply_plant_overrides(overrides, &p, &error) ||
      !validate_plant_params(p, &error)) {
    std::fprintf(stderr, "softjoint_plant_checks: %s\n", error.c_str());
    return 1;
  }
  const double psi = 6894.757, deg = 57.29577951308232;
  PlantParams elastic = p;  // the large-motion dynamics, without the Bouc-Wen pre-yield stiffness
  elastic.hysteresis_torque_Nm = 0.0;
  elastic.hysteresis_pressure_coeff_Nm_per_Pa = 0.0;
  std::printf("check                                   measured            PLANT.md\n");
  for (const auto& [a, b, expect] : std::vector<std::tuple<double, double, const char*>>{{20, 2, "about +63 deg"},
                                                                                         {10, 10, "about 0 deg"}}) {
    std::printf("angle at %2.0f/%2.0f psig (from below/above)  %6.2f / %6.2f deg  %s (band %.2f..%.2f)\n", a, b,
                settled_angle_rad(p, a * psi, b * psi, -10.0) * deg, settled_angle_rad(p, a * psi, b * psi, 10.0) * deg,
                expect, static_equilibrium_rad(p, a * psi, b * psi, 1.0) * deg,
                static_equilibrium_rad(p, a * psi, b * psi, -1.0) * deg);
  }
  for (double pr : {0.0, 10.0, 20.0}) {
    std::printf("static stiffness at %2.0f/%2.0f psig        %6.2f N m/rad      8-55 N m/rad (no hysteresis: %.2f)\n",
                pr, pr, static_stiffness_Nm_per_rad(p, pr * psi, 5.0), static_stiffness_Nm_per_rad(elastic, pr * psi, 1.0));
  }
  for (double pr : {10.0, 20.0}) {
    std::printf("ringing at %2.0f/%2.0f psig, large motion    %6.2f Hz           3-6 Hz (with hysteresis, small: %.2f Hz)\n",
                pr, pr, ringing_frequency_Hz(elastic, pr * psi, 10.0), ringing_frequency_Hz(p, pr * psi, 10.0));
  }
  std::printf("hysteresis loop width at 10/10 psig     %6.2f deg          a few deg (+/-10 N m, 8 s)\n",
              hysteresis_loop_width_rad(p, 10 * psi, 10.0, 8.0) * deg);
  const Plant plant(p, 0);
  std::printf("pneumatic torque, 20 psig, theta = 0    %6.2f N m          about 40 N m\n",
              plant.pneumatic_torque_Nm(0.0, 20 * psi, 0.0));
  return 0;
}
