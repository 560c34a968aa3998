// Equivalent conicity after EN 15302 from a rolling-radius difference: a cone's (closed form),
// and the standard's nine reference combinations E1..E9 (tests/data/en15302: the Δr tables of
// Annex E and the reference conicities with their tolerance band of Annex F, as published with
// the EN 15302 benchmark implementation criogenox/B_ECC-Equivalent-Conicity-Calculation).
#include "dfcont/geometry/conicity.hpp"
#include "dfcont/io/table.hpp"
#include "test_util.hpp"

namespace dfcont::test {

TEST(Conicity, ACone) {
  // Δr = 2 tanγ y: the kinematic oscillation is harmonic with tanγe = tanγ at every amplitude.
  std::vector<double> y, dr;
  for (int i = -100; i <= 100; ++i) y.push_back(0.1 * i), dr.push_back(2 * 0.15 * 0.1 * i);
  const geometry::RollingRadiusDifference r(y, dr, "cone");
  for (double A : {0.5, 2.0, 4.9}) {
    const auto c = r.conicity(A);
    ASSERT_TRUE(c.ok) << c.why;
    EXPECT_TRUE(near_rel(c.tan_gamma_e, 0.15, 1e-10)) << A;
    EXPECT_NEAR(c.y_min, -A, 1e-9);
  }
  const auto beyond = r.conicity(10.5);  // 21 peak to peak on a table 20 wide
  EXPECT_FALSE(beyond.ok);
  EXPECT_NE(beyond.why.find("less than twice"), std::string::npos);
}

TEST(Conicity, AsymmetricConeMovesTheCentre) {
  // Δr = 2 tanγ (y - 1) (a radius difference): the same conicity about y = 1.
  std::vector<double> y, dr;
  for (int i = -100; i <= 100; ++i) y.push_back(0.1 * i), dr.push_back(2 * 0.2 * (0.1 * i - 1.0));
  const auto c = geometry::RollingRadiusDifference(y, dr, "shifted cone").conicity(3.0);
  ASSERT_TRUE(c.ok) << c.why;
  EXPECT_TRUE(near_rel(c.tan_gamma_e, 0.2, 1e-10));
  EXPECT_NEAR(c.y_min + 3.0, 1.0, 1e-9);
}

TEST(Conicity, EN15302ReferenceCombinationsInsideTheirBand) {
  const auto dr = en15302_by_case("en15302_delta_r.csv");
  const auto ref = en15302_by_case("en15302_reference_conicity.csv");
  ASSERT_EQ(dr.size(), 9u);
  for (const auto& [name, cols] : ref) {
    const geometry::RollingRadiusDifference r(dr.at(name).at("y_mm"), dr.at(name).at("delta_r_mm"), name);
    const auto& A = cols.at("amplitude_mm");
    int compared = 0;
    double worst = 0.0;
    for (std::size_t i = 0; i < A.size(); ++i) {
      const auto c = r.conicity(A[i]);
      if (!c.ok) continue;  // the Δr table (about ±7 mm) cannot hold an oscillation this wide

      ++compared;
      EXPECT_GE(c.tan_gamma_e, cols.at("band1_lower")[i]) << name << " at " << A[i] << " mm";
      EXPECT_LE(c.tan_gamma_e, cols.at("band1_upper")[i]) << name << " at " << A[i] << " mm";
      worst = std::max(worst, std::fabs(c.tan_gamma_e - cols.at("tan_gamma_e_ref")[i]));
    }
    EXPECT_GE(compared, 40) << name;  // of 66 amplitudes (1 to 7.5 mm)
    // The reference is given to three decimals; the exact period integral is within a few of them.
    EXPECT_LT(worst, 0.01) << name;
  }
}

}  // namespace dfcont::test

namespace dfcont::test {

// The CLI on the shipped synthetic geometry: its tread is a cone of conicity 0.05 out to the
// flange at 0.025 ft (the table's construction), so amplitudes on the tread give 0.05 and
// larger ones, reaching the flange, more.
TEST(Conicity, CliOnTheShippedGeometry) {
  const auto out = std::filesystem::temp_directory_path() / ("dfcont_conicity_" + std::to_string(::getpid()));
  std::filesystem::remove_all(out);
  std::string err;
  ASSERT_EQ(cli("conicity " + std::string(DFCONT_SOURCE_DIR) + "/cases/data/synthetic_wheelrail.csv --unit ft "
                "--amplitudes 0.005,0.02,0.03 --quiet --out " + out.string(), &err), 0) << err;
  const auto t = io::read_table((out / "conicity.csv").string(), {"label"});
  const auto& g = t.column("tan_gamma_e");
  ASSERT_EQ(g.size(), 3u);
  EXPECT_TRUE(near_rel(g[0], 0.05, 1e-9));
  EXPECT_TRUE(near_rel(g[1], 0.05, 1e-9));
  EXPECT_GT(g[2], 0.06);
  EXPECT_GE(expect_outputs_match_schemas(out), 1);
  std::filesystem::remove_all(out);
}

}  // namespace dfcont::test
