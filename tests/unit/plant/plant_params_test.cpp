#include "plant_params.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <set>

#include "kv_file.hpp"

namespace softjoint::sim {
namespace {

TEST(PlantParams, NominalFileHasEveryFieldExactlyOnceWithAUnitComment) {
  KvMap map;
  std::string error;
  ASSERT_TRUE(parse_kv_file(nominal_plant_params_path(), &map, &error)) << error;
  std::set<std::string> keys;
  for (const ParamField& f : plant_param_fields()) {
    EXPECT_EQ(map.count(f.key), 1u) << f.key;
    EXPECT_TRUE(keys.insert(f.key).second) << "duplicate table key " << f.key;
  }
  EXPECT_EQ(map.size(), plant_param_fields().size());
  // Every line with a value carries a '#' unit comment.
  std::ifstream in(nominal_plant_params_path());
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    EXPECT_NE(line.find('#'), std::string::npos) << "no unit on: " << line;
  }
}

TEST(PlantParams, NominalLoadsAndValidatesWithPlantMdValues) {
  PlantParams p;
  std::string error;
  ASSERT_TRUE(load_plant_params(nominal_plant_params_path(), &p, &error)) << error;
  ASSERT_TRUE(validate_plant_params(p, &error)) << error;
  EXPECT_DOUBLE_EQ(p.valve_conductance_m3_per_s_Pa, 1.5e-8);
  EXPECT_DOUBLE_EQ(p.inertia_kg_m2, 0.04);
  EXPECT_NEAR(p.supply_pressure_Pa, 25.0 * 6894.757, 1.0);
}

TEST(PlantParams, MissingAndUnknownKeysAreErrorsThatNameTheKey) {
  const std::string path = ::testing::TempDir() + "/plant_partial.ini";
  {
    std::ofstream out(path);
    out << "substep_s = 1e-4 # s\n";
  }
  PlantParams p;
  std::string error;
  EXPECT_FALSE(load_plant_params(path, &p, &error));
  EXPECT_NE(error.find("missing plant parameter"), std::string::npos) << error;
  {
    std::ofstream out(path);
    out << "no_such_parameter = 1\n";
  }
  EXPECT_FALSE(load_plant_params(path, &p, &error));
  EXPECT_NE(error.find("no_such_parameter"), std::string::npos) << error;
  std::remove(path.c_str());
}

TEST(PlantParams, OverridesApplyAndAFailedOverrideLeavesParamsUntouched) {
  PlantParams p;
  std::string error;
  ASSERT_TRUE(load_plant_params(nominal_plant_params_path(), &p, &error));
  ASSERT_TRUE(apply_plant_overrides({"inertia_kg_m2=0.06", "bladder_volume_m3 = 2e-3"}, &p, &error)) << error;
  EXPECT_DOUBLE_EQ(p.inertia_kg_m2, 0.06);
  EXPECT_DOUBLE_EQ(p.bladder_volume_m3, 2e-3);
  const PlantParams before = p;
  EXPECT_FALSE(apply_plant_overrides({"inertia_kg_m2=0.09", "bogus=1"}, &p, &error));
  EXPECT_DOUBLE_EQ(p.inertia_kg_m2, before.inertia_kg_m2);
  EXPECT_FALSE(set_plant_param(&p, "inertia_kg_m2", "heavy", &error));
}

TEST(PlantParams, ValidationCatchesUnphysicalValues) {
  PlantParams p;
  std::string error;
  ASSERT_TRUE(load_plant_params(nominal_plant_params_path(), &p, &error));
  PlantParams bad = p;
  bad.joint_limit_min_rad = 2.0;
  EXPECT_FALSE(validate_plant_params(bad, &error));
  bad = p;
  bad.valve_critical_ratio_fill = 1.2;
  EXPECT_FALSE(validate_plant_params(bad, &error));
  bad = p;
  bad.substep_s = 0.0;
  EXPECT_FALSE(validate_plant_params(bad, &error));
  bad = p;
  bad.inertia_kg_m2 = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(validate_plant_params(bad, &error));
  EXPECT_NE(error.find("inertia_kg_m2"), std::string::npos);
}

}  // namespace
}  // namespace softjoint::sim
