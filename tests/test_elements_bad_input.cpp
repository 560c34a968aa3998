// Bad element parameters and DF arguments: errors name the element, parameter and value.
#include <limits>

#include "test_util.hpp"

using dfcont::test::make;
using dfcont::test::throws_with;

TEST(BadInput, ParametersOutOfDomain) {
  EXPECT_TRUE(throws_with([] { make("deadband", {{"K", "-3"}}); }, {"deadband", "'K'", "-3", ">= 0"}));
  EXPECT_TRUE(throws_with([] { make("deadband", {{"delta", "-1"}}); }, {"'delta'", "-1", ">= 0"}));
  EXPECT_TRUE(throws_with([] { make("deadband", {{"delta", "nan"}}); }, {"'delta'", "nan", "finite"}));
  EXPECT_TRUE(throws_with([] { make("jenkins", {{"psi0", "0"}}); }, {"jenkins", "'psi0'", "> 0"}));
  EXPECT_TRUE(throws_with([] { make("saturation", {{"muN", "inf"}}); }, {"'muN'", "finite"}));
  EXPECT_TRUE(throws_with([] { make("cubic", {{"beta", "1x"}}); }, {"'beta'", "'1x'", "not a number"}));
  EXPECT_TRUE(throws_with([] { make("coulomb", {{"mu", "1"}}); }, {"coulomb", "unknown parameter 'mu'", "F0"}));
  EXPECT_TRUE(throws_with([] { make("one_sided", {{"K", "0"}}); }, {"one_sided", "'K'", "> 0"}));
  EXPECT_TRUE(throws_with([] { make("nosuch", {}); }, {"unknown element kind 'nosuch'", "deadband"}));
}

TEST(BadInput, DescribingFunctionArguments) {
  auto db = make("deadband", {});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(throws_with([&] { db->sidf(-1.0, 1.0); }, {"deadband", "amplitude", "-1"}));
  EXPECT_TRUE(throws_with([&] { db->sidf(nan, 1.0); }, {"deadband", "nan"}));
  EXPECT_TRUE(throws_with([&] { db->ridf(0.0, 0.0, 1.0); }, {"sigma > 0"}));
  auto c = make("coulomb", {});
  EXPECT_TRUE(throws_with([&] { c->sidf(1.0, 0.0); }, {"coulomb", "frequency", "> 0"}));
  EXPECT_TRUE(throws_with([&] { c->ridf(0.0, 1.0, 0.0); }, {"sigma_dot"}));
}
