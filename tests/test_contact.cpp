// Rigid wheel/rail contact from profiles: the EN 15302 reference combinations E1..E9 (their
// Δr(y) tables of Annex E and the conicities of Annex F, from the profiles of Annex D, all in
// tests/data/en15302), the analytic S1002/UIC60 against the Manchester benchmark's point
// tables of the same profiles, and the symmetry of identical wheels.
#include "dfcont/geometry/conicity.hpp"
#include "dfcont/geometry/contact.hpp"
#include "dfcont/io/table.hpp"
#include "test_util.hpp"

namespace dfcont::test {
namespace {

const std::string kEN = std::string(DFCONT_TEST_DATA) + "/en15302/";

std::map<std::string, std::map<std::string, std::vector<double>>> by_case(const std::string& file) {
  const io::Table t = io::read_table(kEN + file, {"case", "right_wheel", "left_wheel", "rail"});
  std::map<std::string, std::map<std::string, std::vector<double>>> out;
  const auto& c = t.text_column("case");
  for (std::size_t k = 0; k < t.names.size(); ++k)
    if (!t.columns[k].empty())
      for (std::size_t i = 0; i < c.size(); ++i) out[c[i]][t.names[k]].push_back(t.columns[k][i]);
  return out;
}

// EN 15302's right wheel is the one y moves towards, the seed's (and dfcont's) left.
geometry::ContactGeometry en_case(const std::string& name, bool roll = false) {
  const io::Table t = io::read_table(kEN + "en15302_cases.csv", {"case", "right_wheel", "left_wheel", "rail"});
  const auto& c = t.text_column("case");
  const std::size_t i = static_cast<std::size_t>(std::find(c.begin(), c.end(), name) - c.begin());
  geometry::TrackSetup s;
  auto wheel = [&](const std::string& letter) { return geometry::read_profile(kEN + "en15302_wheel_" + letter + ".csv", {}, false); };
  s.wheel_left = wheel(t.text_column("right_wheel")[i]);
  s.wheel_right = wheel(t.text_column("left_wheel")[i]);
  s.rail_left = s.rail_right = geometry::read_profile(kEN + "en15302_rail_A.csv", {}, true);
  s.r0_left = 0.5 * t.column("right_wheel_diameter_mm")[i];
  s.r0_right = 0.5 * t.column("left_wheel_diameter_mm")[i];
  s.gauge = t.column("track_gauge_mm")[i];
  // The standard's data: gauge taken at the rail table's first point (14 mm below the rail's own
  // origin, 13.5 below its inclined top) and the wheelset kept level; with these its Δr tables
  // come out to 0.0005 mm (median) for wheels B and H.
  s.gauge_height = 14.0 + *std::max_element(s.rail_left.z.begin(), s.rail_left.z.end());
  s.roll = roll;
  return geometry::ContactGeometry(s);
}

}  // namespace

TEST(Contact, EN15302ConicityFromTheProfiles) {
  // Profiles -> contact -> Δr -> conicity, against the standard's Δr tables and its reference
  // conicities with their band (ref ± min(0.05, 0.5 ref)): 459 of 466 amplitudes inside; wheel
  // I's flat worn tread (E4, E8) jumps between contact points and leaves six outside.
  const auto ref_dr = by_case("en15302_delta_r.csv");
  const auto ref_c = by_case("en15302_reference_conicity.csv");
  int in_band = 0, compared = 0;
  for (const auto& [name, cols] : ref_dr) {
    const auto& y = cols.at("y_mm");
    const auto states = en_case(name).table(y);
    std::vector<double> dr, tread_error;
    for (std::size_t i = 0; i < y.size(); ++i) {
      dr.push_back(states[i].dr());
      if (std::fabs(y[i]) <= 5.0) tread_error.push_back(std::fabs(dr.back() - cols.at("delta_r_mm")[i]));
    }
    std::nth_element(tread_error.begin(), tread_error.begin() + tread_error.size() / 2, tread_error.end());
    const bool b_or_h = name == "E2" || name == "E3" || name == "E6" || name == "E7";
    EXPECT_LT(tread_error[tread_error.size() / 2], b_or_h ? 0.002 : 0.06) << name << ": median |Δr error|, |y| <= 5 mm";
    const geometry::RollingRadiusDifference r(y, dr, name);
    const auto& c = ref_c.at(name);
    int n = 0, in = 0;
    for (std::size_t i = 0; i < c.at("amplitude_mm").size(); ++i) {
      const double A = c.at("amplitude_mm")[i];
      const auto k = r.conicity(A);
      if (!k.ok) continue;
      const bool inside = k.tan_gamma_e >= c.at("band1_lower")[i] && k.tan_gamma_e <= c.at("band1_upper")[i];
      ++n, in += inside;
      if (A <= 1.5) EXPECT_TRUE(inside) << name << " A " << A << ": " << k.tan_gamma_e;
    }
    EXPECT_GE(n, 35) << name;
    EXPECT_GE(in, 0.9 * n) << name << ": " << in << " of " << n << " amplitudes inside band 1";
    in_band += in, compared += n;
  }
  EXPECT_GE(in_band, 0.98 * compared) << in_band << " of " << compared;
}

TEST(Contact, IdenticalWheelsGiveAnOddTable) {
  // E1 (wheels A/A, equal diameters): dr and roll are odd in y, the two contacts mirror.
  const auto g = en_case("E1", true);
  for (double y : {0.7, 2.3, 4.1, 6.2}) {
    const auto p = g.solve(y), m = g.solve(-y);
    EXPECT_NEAR(p.dr(), -m.dr(), 1e-9) << y;
    EXPECT_NEAR(p.roll, -m.roll, 1e-12) << y;
    EXPECT_NEAR(p.left.wheel_y, m.right.wheel_y, 1e-9) << y;
    EXPECT_GT(p.dr(), 0.0) << y;  // y towards the left wheel: it rolls on its larger radius
    EXPECT_GT(p.roll, 0.0) << y;
  }
}

TEST(Contact, AnalyticS1002AndUIC60MatchTheBenchmarkPointTables) {
  // The same standard pair from two sources: dfcont's S1002 sections and UIC60 arcs (rail
  // inclined 1:40 here), and the Manchester benchmark's SIMPACK point tables (z down, the
  // wheel's y mirrored, the rail already inclined). Gauge 1435, flange back 1360, r0 460.
  auto setup = [](geometry::Profile wheel, geometry::Profile rail) {
    geometry::TrackSetup s;
    s.wheel_left = s.wheel_right = std::move(wheel);
    s.rail_left = s.rail_right = std::move(rail);
    return geometry::ContactGeometry(s);
  };
  const std::string dir = std::string(DFCONT_TEST_DATA) + "/profiles/";
  const auto wheel = geometry::s1002_wheel(0.1), rail = geometry::inclined(geometry::uic60_rail(0.1), 1.0 / 40.0);
  const auto wheel_table = geometry::read_profile(dir + "mbench_s1002_v3_points.csv", {true, true}, false);
  const auto rail_table = geometry::read_profile(dir + "mbench_uic60_v3_points.csv", {true, false}, true);
  const auto analytic = setup(wheel, rail), other_wheel = setup(wheel_table, rail), other_rail = setup(wheel, rail_table);
  for (double y = -9.0; y <= 9.0; y += 0.5) {
    const auto a = analytic.solve(y), w = other_wheel.solve(y), r = other_rail.solve(y);
    // The wheel sections reproduce the table's points to 6e-7 mm (its 0.4 mm spacing, linear in
    // between, is what differs); the arc-built rail is within 0.03 mm of the benchmark rail,
    // which moves the tread contact on the near-conformal crown.
    EXPECT_NEAR(a.dr(), w.dr(), std::fabs(y) <= 5.0 ? 0.01 : 0.1) << y;
    if (std::fabs(y) <= 5.0) EXPECT_NEAR(a.dr(), r.dr(), 0.06) << y;
  }
}

}  // namespace dfcont::test
