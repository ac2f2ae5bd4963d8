#include "kv_file.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace softjoint::sim {
namespace {

TEST(KvFile, ParsesKeysValuesAndIgnoresCommentsAndBlankLines) {
  KvMap map;
  std::string error;
  ASSERT_TRUE(parse_kv_text("# header\n\n a = 1.5  # unit\nb.c=hello world\n", &map, &error)) << error;
  ASSERT_EQ(map.size(), 2u);
  EXPECT_EQ(map["a"].value, "1.5");
  EXPECT_EQ(map["a"].line, 3);
  EXPECT_EQ(map["b.c"].value, "hello world");
}

TEST(KvFile, RejectsDuplicatesMissingEqualsBadKeysAndEmptyValues) {
  std::string error;
  KvMap m1;
  EXPECT_FALSE(parse_kv_text("a = 1\na = 2\n", &m1, &error));
  EXPECT_NE(error.find("line 2"), std::string::npos);
  EXPECT_NE(error.find("duplicate"), std::string::npos);
  KvMap m2;
  EXPECT_FALSE(parse_kv_text("just words\n", &m2, &error));
  KvMap m3;
  EXPECT_FALSE(parse_kv_text("bad key = 1\n", &m3, &error));
  KvMap m4;
  EXPECT_FALSE(parse_kv_text("a = # nothing\n", &m4, &error));
}

TEST(KvFile, MissingFileIsAnError) {
  KvMap map;
  std::string error;
  EXPECT_FALSE(parse_kv_file("/nonexistent/softjoint.ini", &map, &error));
  EXPECT_NE(error.find("cannot open"), std::string::npos);
}

TEST(KvFile, OverrideSplitsAtTheFirstEquals) {
  std::string key, value, error;
  ASSERT_TRUE(parse_kv_override(" k_3 = 5 ", &key, &value, &error));
  EXPECT_EQ(key, "k_3");
  EXPECT_EQ(value, "5");
  EXPECT_FALSE(parse_kv_override("novalue", &key, &value, &error));
}

TEST(KvFile, ParseDoubleIsStrict) {
  double v = 0.0;
  EXPECT_TRUE(parse_double(" 1.5e-3 ", &v));
  EXPECT_DOUBLE_EQ(v, 1.5e-3);
  EXPECT_FALSE(parse_double("1.5x", &v));
  EXPECT_FALSE(parse_double("", &v));
  EXPECT_TRUE(parse_double("nan", &v));
  EXPECT_TRUE(std::isnan(v));
}

}  // namespace
}  // namespace softjoint::sim
