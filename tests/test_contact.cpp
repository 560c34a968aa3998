// Rigid wheel/rail contact from profiles: the EN 15302 reference combinations E1..E9 (their
// Δr(y) tables of Annex E and the conicities of Annex F, from the profiles of Annex D, all in
// tests/data/en15302), the analytic S1002/UIC60 against the Manchester benchmark's point
// tables of the same profiles, and the symmetry of identical wheels.
#include "dfcont/geometry/conicity.hpp"
#include "dfcont/geometry/contact.hpp"
#include "dfcont/io/table.hpp"
#include <nlohmann/json.hpp>
#include <unistd.h>
#include "test_util.hpp"

namespace dfcont::test {
namespace {

const std::string kEN = std::string(DFCONT_TEST_DATA) + "/en15302/";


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
  // I's flat worn tread (E4, E8) jumps between contact points and leaves six outside, E2 one.
  const auto ref_dr = en15302_by_case("en15302_delta_r.csv");
  const auto ref_c = en15302_by_case("en15302_reference_conicity.csv");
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

namespace {

// The lowest point of one yawed, rolled wheel over its rail by brute force: every profile vertex's
// circle (those within `near` mm of wheel_y) sampled in angle, each point yawed, rolled and set
// against the rail below it.
struct Lowest {
  double gap = 1e300, radius = 0.0, x = 0.0, rail_y = 0.0;
};
Lowest brute_force(const geometry::TrackSetup& s, bool left, double y, double yaw, double roll, double wheel_y, double near,
                   double dtheta) {
  const geometry::Profile& w = left ? s.wheel_left : s.wheel_right;
  const geometry::Profile& rail = left ? s.rail_left : s.rail_right;
  const double sign = left ? 1.0 : -1.0, r0 = left ? s.r0_left : s.r0_right;
  const double Xw = 0.5 * s.flange_back + s.tape_offset, Xr = 0.5 * s.gauge - geometry::gauge_point(rail, s.gauge_height);
  Lowest best;
  for (std::size_t i = 0; i < w.y.size(); ++i) {
    if (std::fabs(w.y[i] - wheel_y) > near) continue;
    const double r = r0 - w.z[i], Yw = sign * (Xw + w.y[i]);
    for (double th = -0.04; th <= 0.04; th += dtheta) {  // the contact lies within 0.03 rad of the bottom
      const double xw = r * std::sin(th), Zw = -r * std::cos(th);
      const double X = xw * std::cos(yaw) - Yw * std::sin(yaw), Y = xw * std::sin(yaw) + Yw * std::cos(yaw);
      const double Yt = y + std::cos(roll) * Y - std::sin(roll) * Zw, Zt = std::sin(roll) * Y + std::cos(roll) * Zw;
      const double ry = sign * Yt - Xr;  // in the rail's local frame
      if (ry < rail.y.front() || ry > rail.y.back()) continue;
      const double g = Zt - rail.z_at(ry);
      if (g < best.gap) best = {g, r, X, ry};
    }
  }
  return best;
}

geometry::TrackSetup s1002_uic60(double step) {
  geometry::TrackSetup s;
  s.wheel_left = s.wheel_right = geometry::s1002_wheel(step);
  s.rail_left = s.rail_right = geometry::inclined(geometry::uic60_rail(step), 1.0 / 40.0);
  return s;
}

}  // namespace

TEST(Contact, YawedWheelsetMatchesABruteForceSearchOfTheWheelSurface) {
  // S1002 on UIC60 1:40 (1435 / 1360 / 460), on the tread and on the flange. At dfcont's roll
  // both wheels' lowest points, found by sampling the yawed circles through the profile's vertices
  // in angle, sit equally high above their rails (both touch), and the touching circle and its
  // place along the track are dfcont's. Profiles at h = 0.01 mm and circles within 3 mm of
  // dfcont's contact; a coarse search over the whole wheel (0.1 mm) finds nothing lower elsewhere.
  // Tolerances from the vertex spacing: a yawed circle projects near its bottom onto a parabola of
  // curvature 1 / (r sin^2 yaw), so between vertex circles the sampled surface rises by up to
  // h^2 / (8 r sin^2 yaw) (dfcont interpolates there); along the track the contact moves by its
  // lateral offset on the circle over tan(yaw), so half a vertex spacing across is h / (2 tan yaw).
  const auto fine = s1002_uic60(0.01), coarse = s1002_uic60(0.1);
  const double h = 0.01;
  for (const auto& [y, yaw] : std::vector<std::pair<double, double>>{{2.0, 0.005}, {6.5, 0.01}, {-4.0, -0.008}}) {
    auto s = fine;
    s.yaw = yaw;
    const auto st = geometry::ContactGeometry(s).solve(y);
    EXPECT_EQ(st.yaw, yaw);
    const Lowest L = brute_force(s, true, y, yaw, st.roll, st.left.wheel_y, 3.0, 2e-5);
    const Lowest R = brute_force(s, false, y, yaw, st.roll, st.right.wheel_y, 3.0, 2e-5);
    const double sn = std::sin(yaw), scallop = h * h / (8.0 * 460.0 * sn * sn), along = h / (2.0 * std::fabs(std::tan(yaw)));
    EXPECT_NEAR(L.gap, R.gap, scallop) << y;
    EXPECT_NEAR(st.left.radius, L.radius, 0.01) << y;
    EXPECT_NEAR(st.right.radius, R.radius, 0.01) << y;
    EXPECT_NEAR(st.left.x, L.x, along) << y;
    EXPECT_NEAR(st.right.x, R.x, along) << y;
    EXPECT_NEAR(st.left.rail_y, L.rail_y, 0.01) << y;
    EXPECT_NEAR(st.right.rail_y, R.rail_y, 0.01) << y;
    auto c = coarse;
    c.yaw = yaw;
    const auto cs = geometry::ContactGeometry(c).solve(y);
    const Lowest Lc = brute_force(c, true, y, yaw, cs.roll, 0.0, 1e9, 1e-4), Rc = brute_force(c, false, y, yaw, cs.roll, 0.0, 1e9, 1e-4);
    EXPECT_NEAR(Lc.gap, Rc.gap, 2e-3) << y;
    EXPECT_NEAR(cs.left.rail_y, Lc.rail_y, 0.1) << y;
  }
  // The flange contact leads by about r tan(gamma) tan(yaw) (Wickens; gamma the contact angle),
  // less the wheel's own shift -Y tan(yaw) along the track.
  auto s = fine;
  s.yaw = 0.01;
  const auto fl = geometry::ContactGeometry(s).solve(6.5);
  const double lead = fl.left.x + (0.5 * s.flange_back + s.tape_offset + fl.left.wheel_y) * 0.01;
  EXPECT_NEAR(lead, fl.left.radius * std::tan(fl.left.angle) * 0.01, 0.05 * lead);
  // A vanishing yaw gives the unyawed contact; yaw_per_mm makes it proportional to y.
  s = coarse;
  s.yaw = 1e-9;
  const auto tiny = geometry::ContactGeometry(s).solve(3.0);
  s.yaw = 0.0;
  const auto none = geometry::ContactGeometry(s).solve(3.0);
  EXPECT_NEAR(tiny.dr(), none.dr(), 1e-6);
  EXPECT_NEAR(tiny.roll, none.roll, 1e-9);
  s.yaw_per_mm = 1e-3;
  EXPECT_EQ(geometry::ContactGeometry(s).solve(4.0).yaw, 4e-3);
}

namespace {
double result(const std::filesystem::path& summary, const std::string& name) {
  std::ifstream in(summary);
  return nlohmann::json::parse(in).at("results").at(name).at("value").get<double>();
}
}  // namespace

TEST(Contact, GeometryCommandWritesTheTableAWheelsetReads) {
  // dfcont geometry on the shipped pair, its table in ft; the S1002 hunting case reads the
  // geometry case directly, and the same locus comes out when it reads the written CSV instead.
  namespace fs = std::filesystem;
  const fs::path out = fs::temp_directory_path() / ("dfcont_geometry_" + std::to_string(::getpid()));
  fs::remove_all(out);
  const std::string cases = std::string(DFCONT_SOURCE_DIR) + "/cases/";
  std::string err;
  ASSERT_EQ(cli("geometry " + cases + "geometry_s1002_uic60.ini --set table.unit=ft --quiet --out " + (out / "g").string(), &err), 0) << err;
  const auto t = io::read_table((out / "g" / "geometry.csv").string(), {"label"});
  ASSERT_EQ(t.column("y").size(), 201u);
  for (double c : t.column("converged")) EXPECT_EQ(c, 1.0);
  // Flange contact (the left contact angle above 60 degrees) once y passes the flangeway clearance.
  const double flange = result(out / "g" / "summary.json", "flange_contact_y") * 304.8;
  EXPECT_GT(flange, 5.0);
  EXPECT_LT(flange, 8.0);
  EXPECT_GE(expect_outputs_match_schemas(out / "g"), 3);
  // Exit 1: the S1002 locus still falls in speed where it reaches A_max (no fold, so no nonlinear
  // critical speed); the loci from the case and from the written table are the same.
  ASSERT_EQ(cli("hunting " + cases + "wheelset_s1002.ini --quiet --out " + (out / "ini").string(), &err), 1) << err;
  ASSERT_EQ(cli("hunting " + cases + "wheelset_s1002.ini --set wheelset.geometry=" + (out / "g" / "geometry.csv").string() +
                " --set wheelset.geometry_unit= --quiet --out " + (out / "csv").string(), &err), 1) << err;
  EXPECT_TRUE(near_rel(result(out / "ini" / "summary.json", "linear_critical_speed"),
                       result(out / "csv" / "summary.json", "linear_critical_speed"), 1e-9));
  const auto a = io::read_table((out / "ini" / "branch.csv").string(), {"label"}).column("V");
  const auto b = io::read_table((out / "csv" / "branch.csv").string(), {"label"}).column("V");
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(near_rel(a[i], b[i], 1e-9)) << i;
  fs::remove_all(out);
}

TEST(Contact, BadGeometryCasesNameTheKey) {
  const std::string c = std::string(DFCONT_SOURCE_DIR) + "/cases/geometry_s1002_uic60.ini";
  auto fails = [&](const std::string& set, std::initializer_list<const char*> words) {
    std::string err;
    EXPECT_EQ(cli("geometry " + c + " --set " + set + " --quiet --out /tmp/dfcont_never_written", &err), 2) << set;
    for (const char* w : words) EXPECT_NE(err.find(w), std::string::npos) << set << ": " << err;
    EXPECT_FALSE(std::filesystem::exists("/tmp/dfcont_never_written")) << set;
  };
  fails("wheel.profile=missing.csv", {"wheel.profile", "missing.csv"});
  fails("rail.profile=s1002", {"rail.profile", "wheel profile"});
  fails("track.flange_back=1500", {"track.flange_back", "1500"});
  fails("table.unit=yd", {"table.unit", "yd"});
  fails("wheel.r0=-1", {"wheel.r0"});
}

}  // namespace dfcont::test
