// The vehicle language: parameters and expressions (muParser), bodies, masses, connections by
// lever arms and wheelset contacts, assembled by virtual work. Checked against the built-in
// C++ wheelset (seed 2-15/2-16), against the inertia coefficients of the seed's freight-car
// equations 2-26, 2-27, 2-31..2-33, and for every kind of bad input.
#include <cmath>
#include <filesystem>
#include <fstream>

#include "dfcont/analysis/case.hpp"
#include "dfcont/analysis/hunting.hpp"
#include "dfcont/models/builtin_models.hpp"
#include "dfcont/models/expressions.hpp"
#include "dfcont/problems/limit_cycle.hpp"
#include "dfcont/simulation/steady_state.hpp"
#include "test_util.hpp"

using namespace dfcont;

namespace {
std::string case_path(const std::string& name) { return std::string(DFCONT_SOURCE_DIR) + "/cases/" + name; }

double rel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) { return (a - b).norm() / std::max(b.norm(), 1e-300); }

// A one-body vehicle from overrides only; `extra` adds or replaces keys.
model::Model small(const std::vector<std::string>& extra) {
  return test::model_from_sets({"model.type=vehicle", "parameters.V=10", "parameters.m=2", "parameters.k=50",
                                "body.b.dofs=y", "body.b.mass=m", "connection.s.kind=linear", "connection.s.z=y",
                                "connection.s.k=k"},
                               extra);
}
}  // namespace

TEST(VehicleModel, WheelsetIsTheBuiltInModel) {
  // Independent source: the C++ model of seed 2-15/2-16 (models/builtin_models.cpp).
  auto a = analysis::load_hunting_case(case_path("vehicle_wheelset.ini"));
  auto b = analysis::load_hunting_case(case_path("wheelset_deadband.ini"));
  ASSERT_EQ(a.model.elements.size(), b.model.elements.size());
  for (double V : {40.0, 100.0, 131.0, 500.0}) {
    const auto ma = a.model.at(V), mb = b.model.at(V);
    EXPECT_LE(rel(ma.M, mb.M), 1e-12);
    EXPECT_LE(rel(ma.C, mb.C), 1e-12);
    EXPECT_LE(rel(ma.K, mb.K), 1e-12);
    EXPECT_LE(rel(ma.Bu, mb.Bu), 1e-12);
    for (std::size_t e = 0; e < mb.c.size(); ++e) {
      EXPECT_LE(rel(ma.c[e], mb.c[e]), 1e-12);
      EXPECT_LE(rel(ma.b[e], mb.b[e]), 1e-12);
      EXPECT_LE(rel(ma.g[e], mb.g[e]), 1e-12);
    }
  }
  a.options.quiet = b.options.quiet = true;
  const auto ra = analysis::trace_hunting(a.model, a.options);
  const auto rb = analysis::trace_hunting(b.model, b.options);
  const auto fa = test::specials(ra, "V", {core::SpecialKind::fold}), fb = test::specials(rb, "V", {core::SpecialKind::fold});
  ASSERT_EQ(fa.size(), fb.size());
  ASSERT_FALSE(fa.empty());
  for (std::size_t i = 0; i < fa.size(); ++i) EXPECT_TRUE(test::near_rel(fa[i].x, fb[i].x, 1e-12));
}

TEST(VehicleModel, DerivedParametersFollowTheirBase) {
  // f33 = f11 (W/15000)^(2/3) (the example): changing W or f11 moves K and C by it.
  auto m = small({"parameters.W=30000", "parameters.f11=3e6", "parameters.f33=f11 * (W / 15000)^(2/3)",
                  "connection.creep.kind=linear", "connection.creep.zdot=y/V", "connection.creep.on=y", "connection.creep.k=f33"});
  const double f33 = 3e6 * std::pow(2.0, 2.0 / 3.0);
  EXPECT_TRUE(test::near_rel(m.at(10).C(0, 0), f33 / 10, 1e-14));
  EXPECT_TRUE(test::near_rel(m.at(25).C(0, 0), f33 / 25, 1e-14));  // 1/V found by the assembly
  const auto m2 = m.with("W", 15000);
  EXPECT_TRUE(test::near_rel(m2.at(10).C(0, 0), 3e6 / 10, 1e-14));
  const auto m3 = m.with("f11", 1e6);
  EXPECT_TRUE(test::near_rel(m3.at(10).C(0, 0), 1e6 * std::pow(2.0, 2.0 / 3.0) / 10, 1e-14));
  EXPECT_TRUE(test::throws_with([&] { (void)m.with("f33", 1.0); }, {"no parameter 'f33'"}));  // derived
}

TEST(VehicleModel, DecimalLiteralsReadAsCxxDoes) {
  // Expressions read decimal literals in every form: each against the compiler's own reading of
  // the same literal; a malformed exponent or a second decimal point is an error.
  models::SymbolTable t;
  t.declare("x", "parameter", "test");
  t.slot("x") = 2.0;
  auto value = [&](const std::string& text) { return models::Expression(t, text, "test").value(); };
  EXPECT_EQ(value("1.5e-3 * x"), 1.5e-3 * 2.0);
  EXPECT_EQ(value("2E+2 + .25 + 4. + 0.1"), 2E+2 + .25 + 4. + 0.1);
  EXPECT_EQ(value("x * 12345.678901234567e-3"), 2.0 * 12345.678901234567e-3);
  EXPECT_EQ(value("x^2e0"), 4.0);
  EXPECT_TRUE(test::throws_with([&] { (void)value("1e+ * x"); }, {"test = '1e+ * x'"}));
  EXPECT_TRUE(test::throws_with([&] { (void)value("1.5.3 * x"); }, {"test = '1.5.3 * x'"}));
}

TEST(VehicleModel, AnyBaseParameterIsTheContinuationParameter) {
  // The wheelset with its creep coefficient f11 as the parameter: same matrices at f11 = 3e6.
  auto a = analysis::load_hunting_case(case_path("vehicle_wheelset.ini"), {"model.parameter=f11"});
  auto b = analysis::load_hunting_case(case_path("wheelset_deadband.ini"));
  EXPECT_EQ(a.model.parameter(), "f11");
  EXPECT_DOUBLE_EQ(a.model.parameter_value(), 3e6);
  const auto ma = a.model.at(3e6), mb = b.model.at(100);
  EXPECT_LE(rel(ma.C, mb.C), 1e-12);
  EXPECT_LE(rel(ma.K, mb.K), 1e-12);
  // C = 2 f11/V: d/df11 = 2/V = 0.02 (analytic derivative for the continuation core).
  model::Matrices d;
  a.model.dp(3e6, d);
  EXPECT_TRUE(test::near_rel(d.C(0, 0), 0.02, 1e-12));
  EXPECT_TRUE(test::near_rel(d.K(0, 1), -2.0, 1e-12));
}

TEST(VehicleModel, FreightCarInertiasAreSeedEquations) {
  // Seed 2-26, 2-27 (truck yaw and warp), 2-31..2-33 (car body) with Table 2-3 (light car),
  // L_T = 68/24 ft: the inertia coefficients as printed, from the kinematics by virtual work.
  auto c = analysis::load_hunting_case(case_path("freight_car_light.ini"));
  const auto m = c.model.at(100);
  const double IW = 448.5, ISF = 77.6, LT = 68.0 / 24.0, MW = 76.6, d = 3.25, MF = 24, IB = 178.6, MC = 1102, MB = 36.1;
  const double h2 = 2.99, LC = 16.9, ICY = 2.34e5, ICZ = 1.3e4, IBZ = 178.6;
  auto at = [&](const char* r, const char* s) {
    const auto& n = c.model.dofs();
    return m.M(std::find(n.begin(), n.end(), r) - n.begin(), std::find(n.begin(), n.end(), s) - n.begin());
  };
  EXPECT_TRUE(test::near_rel(at("y_TF", "y_TF"), 2 * (MF + MW), 1e-14));                            // 2-25
  EXPECT_TRUE(test::near_rel(at("psi_TF", "psi_TF"), 2 * IW + 2 * ISF + 2 * LT * LT * MW + 2 * d * d * MF + IB, 1e-14));
  EXPECT_TRUE(test::near_rel(at("psi_TF", "psi_WF"), 2 * IW + 2 * d * d * MF + IB, 1e-14));        // 2-26
  EXPECT_TRUE(test::near_rel(at("psi_WF", "psi_WF"), 2 * IW + 2 * d * d * MF + IB, 1e-14));        // 2-27
  EXPECT_TRUE(test::near_rel(at("y_C", "y_C"), MC + 2 * MB, 1e-14));                                // 2-31
  EXPECT_TRUE(test::near_rel(at("y_C", "phi_C"), 2 * h2 * MB, 1e-14));
  EXPECT_TRUE(test::near_rel(at("psi_C", "psi_C"), ICY + 2 * LC * LC * MB, 1e-14));                 // 2-32
  EXPECT_TRUE(test::near_rel(at("phi_C", "phi_C"), ICZ + 2 * IBZ + 2 * h2 * h2 * MB, 1e-14));       // 2-33
  EXPECT_EQ(at("y_TF", "psi_TF"), 0.0);
  EXPECT_EQ(at("y_C", "psi_C"), 0.0);
  // 2-33's gravity term -h2 (m_C + 2 m_B) g phi_C is the only linear roll stiffness; the lateral
  // suspension acts on y_T - (y_C + L_C psi_C + h2 phi_C) and pushes back along the same lever arms.
  EXPECT_TRUE(test::near_rel(m.K(8, 8), -h2 * (MC + 2 * MB) * 32.2, 1e-14));
  const auto& e = c.model.elements;
  const auto lat = std::find_if(e.begin(), e.end(), [](const auto& t) { return t.element->label().find("lateral_front") != std::string::npos; });
  ASSERT_NE(lat, e.end());
  const Eigen::VectorXd expect = (Eigen::VectorXd(9) << 1, 0, 0, 0, 0, 0, -1, -LC, -h2).finished();
  EXPECT_LE((m.c[lat - e.begin()] - expect).norm(), 1e-14);
  EXPECT_LE((m.b[lat - e.begin()] - expect).norm(), 1e-14);
}

TEST(VehicleModel, FreightCarCreepageCarriesTheWheelsetRollRate) {
  // Figure 2-21: the lateral creepage is (y_W' + r0 phi_W')/V - psi with phi_W = a1 y_W / a, so
  // the 1/V parts of C (C1) of a truck are, by the kinematics y_W = y_T +- L_T psi_T (Table 2-3,
  // light car), as below; the rail inputs enter through y_W - y_R.
  auto c = analysis::load_hunting_case(case_path("freight_car_light.ini"));
  const double f11 = 1.15e6, f12 = 6750, f22 = 42.1, f33 = 1.262e6, r0 = 1.375, a1 = 0.05, a = 2.48, LT = 68.0 / 24.0;
  const double roll = 1 + r0 * a1 / a;
  const auto& n = c.model.dofs();
  auto idx = [&](const char* s) { return static_cast<std::size_t>(std::find(n.begin(), n.end(), s) - n.begin()); };
  auto C1 = [&](const char* r, const char* s) { return c.model.C[idx(r)][idx(s)].cinv; };
  EXPECT_TRUE(test::near_rel(C1("y_TF", "y_TF"), 4 * f11 * roll, 1e-12));
  EXPECT_TRUE(test::near_rel(C1("psi_TF", "y_TF"), -4 * f12 * roll, 1e-12));
  EXPECT_TRUE(test::near_rel(C1("psi_WF", "y_TF"), -4 * f12 * roll, 1e-12));
  EXPECT_TRUE(test::near_rel(C1("psi_TF", "psi_TF"), 4 * f11 * LT * LT * roll + 4 * f33 * a * a + 4 * f22, 1e-12));
  EXPECT_TRUE(test::near_rel(C1("y_TF", "psi_TF"), 4 * f12, 1e-12));  // the roll parts of the two axles cancel
  EXPECT_TRUE(test::near_rel(C1("y_TR", "y_TR"), 4 * f11 * roll, 1e-12));
  // Leading axle's rail input: the roll follows y_W - y_R (the creepage itself is absolute), so
  // 2 f11 r0 a1 / (a V) y_R1' on the truck's lateral equation.
  const auto& in = c.model.inputs;
  const auto r1 = static_cast<std::size_t>(std::find(in.begin(), in.end(), "y_R1") - in.begin());
  EXPECT_TRUE(test::near_rel(c.model.Bd[idx("y_TF")][r1].cinv, 2 * f11 * r0 * a1 / a, 1e-12));
  // Off: the creepage of eqs 2-25..2-27.
  std::vector<std::string> off;
  for (const char* w : {"w1", "w2", "w3", "w4"}) off.push_back(std::string("wheelset.") + w + ".roll_creepage=false");
  auto o = analysis::load_hunting_case(case_path("freight_car_light.ini"), off);
  EXPECT_TRUE(test::near_rel(o.model.C[idx("y_TF")][idx("y_TF")].cinv, 4 * f11, 1e-12));
  EXPECT_TRUE(test::throws_with([] { (void)analysis::load_case(case_path("freight_car_light.ini"), {"wheelset.w1.roll_creepage=maybe"}); },
                                {"wheelset.w1.roll_creepage", "'maybe'", "true or false"}));
}

TEST(VehicleModel, FreightCarLinearCriticalSpeedsOfTheIndependentTranscription) {
  // Issue 38: an independent transcription of eqs 2-25..2-37 and Figure 2-21 with Table 2-3 and
  // L_T = 68/24 ft gives the linear critical speed (viscous damping, no flange contact) 145.357
  // ft/s at 11.933 rad/s (light) and 301.802 ft/s at 24.112 rad/s (loaded); the seed's text has
  // about 144 ft/s and 12 rad/s for the light car (section 4.3, Figure 4-5).
  const struct { const char* file; double V, w; } cars[] = {{"freight_car_light.ini", 145.357, 11.933},
                                                            {"freight_car_loaded.ini", 301.802, 24.112}};
  for (const auto& car : cars) {
    auto c = analysis::load_hunting_case(case_path(car.file));
    const auto h = model::linear_hopf(c.model, 20, 400);
    ASSERT_TRUE(h.found) << h.why;
    EXPECT_TRUE(test::near_rel(h.p, car.V, 5e-4)) << car.file << " " << h.p;
    EXPECT_TRUE(test::near_rel(h.w, car.w, 5e-4)) << car.file << " " << h.w;
  }
  // The roll rate alone accounts for 4.90 of the light car's 5.14 ft/s above the old case's
  // 140.21 (the transcription); the README quotes 4.9.
  std::vector<std::string> off;
  for (const char* w : {"w1", "w2", "w3", "w4"}) off.push_back(std::string("wheelset.") + w + ".roll_creepage=false");
  const auto h = model::linear_hopf(analysis::load_hunting_case(case_path("freight_car_light.ini"), off).model, 20, 400);
  ASSERT_TRUE(h.found) << h.why;
  EXPECT_NEAR(145.357 - h.p, 4.90, 0.05) << h.p;
}

TEST(VehicleModel, TabulatedRollRateOnALinearTableIsTheConicalWheel) {
  // The roll rate from a geometry table: its linear part phi'(0) enters the matrices and the rest
  // is an element. On a table that is exactly the conical wheel (dr/2 = lambda y, ddelta = 0,
  // phi = a1 y / a) the matrices are the conical wheelset's and the element's DF vanishes.
  const std::string table = ::testing::TempDir() + "/dfcont_linear_geometry.csv";
  {
    std::ofstream t(table);
    t << "y,dr,ddelta,phi\n";
    for (double y : {-0.05, 0.0, 0.05}) t << y << "," << 2 * 0.05 * y << ",0," << 0.05 * y / 2.5 << "\n";
  }
  const std::vector<std::string> body = {"model.type=vehicle", "model.inputs=y_R", "parameters.V=100", "parameters.M_w=90",
                                         "parameters.I_wz=360", "parameters.f11=3e6", "parameters.f12=2000", "parameters.f33=3e6",
                                         "parameters.a=2.5", "parameters.r0=1.75", "parameters.W=30000", "parameters.delta0=0",
                                         "body.w.dofs=y_w, psi_w", "body.w.mass=M_w, I_wz", "wheelset.ax.lateral=y_w",
                                         "wheelset.ax.yaw=psi_w", "wheelset.ax.rail=y_R", "connection.k.kind=linear",
                                         "connection.k.z=y_w", "connection.k.k=1e4"};
  const auto conical = test::model_from_sets(body, {"parameters.lambda=0.05", "parameters.a1=0.05"});
  const auto tab = test::model_from_sets(body, {"wheelset.ax.geometry=" + table});
  for (double V : {50.0, 200.0}) {
    const auto mc = conical.at(V), mt = tab.at(V);
    EXPECT_LE(rel(mt.C, mc.C), 1e-12) << V;
    EXPECT_LE(rel(mt.Bd, mc.Bd), 1e-12) << V;
    EXPECT_GT(rel(mc.C, test::model_from_sets(body, {"parameters.lambda=0.05", "parameters.a1=0.05",
                                                     "wheelset.ax.roll_creepage=false"}).at(V).C), 1e-3);
  }
  const auto rr = std::find_if(tab.elements.begin(), tab.elements.end(),
                               [](const auto& t) { return t.element->name() == "ax_roll_rate"; });
  ASSERT_NE(rr, tab.elements.end());
  EXPECT_LE(std::abs(rr->element->sidf(0.03, 10.0)), 1e-15);
  std::filesystem::remove(table);
}

TEST(VehicleModel, BadInputNamesFileKeyAndValue) {
  using test::throws_with;
  EXPECT_TRUE(throws_with([] { small({"parameters.a=b+1", "parameters.b=2*a"}); }, {"parameters.", "depends on itself"}));
  EXPECT_TRUE(throws_with([] { small({"connection.s.k=kk"}); }, {"'kk'", "not defined", "did you mean 'k'"}));
  EXPECT_TRUE(throws_with([] { small({"parameters.q=1/(m-2)"}); }, {"parameters.q", "not finite"}));
  EXPECT_TRUE(throws_with([] { small({"connection.s.z=y*y"}); }, {"connection.s.z", "not linear"}));
  EXPECT_TRUE(throws_with([] { small({"connection.s.z=y+1"}); }, {"constant term"}));
  EXPECT_TRUE(throws_with([] { small({"connection.s.z=0*y"}); }, {"zero for every DOF"}));
  EXPECT_TRUE(throws_with([] { small({"connection.s.z=yy"}); }, {"'yy'", "not defined", "did you mean 'y'"}));
  EXPECT_TRUE(throws_with([] { small({"body.b.mass=-m"}); }, {"must be > 0"}));
  EXPECT_TRUE(throws_with([] { small({"connection.s.k=k/V^2"}); }, {"K(y, y)", "not of the form"}));
  EXPECT_TRUE(throws_with([] { small({"connection.f.kind=deadband", "connection.f.z=y", "connection.f.K=V", "connection.f.delta=1"}); },
                          {"element 'f'", "change with V"}));
  EXPECT_TRUE(throws_with([] { small({"connection.f.kind=deadband", "connection.f.z=y", "connection.f.K=1"}); }, {"missing key 'delta'"}));
  EXPECT_TRUE(throws_with([] { small({"connection.f.kind=springy", "connection.f.z=y"}); }, {"springy"}));
  EXPECT_TRUE(throws_with([] { small({"model.parameter=W"}); }, {"model.parameter", "not a base parameter"}));
  EXPECT_TRUE(throws_with([] { small({"connection.s.frob=1"}); }, {"connection.s.frob", "unknown key"}));
  EXPECT_TRUE(throws_with([] { small({"connection.s.k=2*kk+1"}); }, {"uses 'kk'", "did you mean 'k'"}));
  EXPECT_TRUE(throws_with([] { small({"parameters.V=2*m+"}); }, {"parameters.V", "not an expression"}));
}

TEST(VehicleModel, ErrorsGiveTheCaseFileLine) {
  const std::string path = ::testing::TempDir() + "/vehicle_bad.ini";
  std::ofstream(path) << "[model]\ntype = vehicle\n[parameters]\nV = 10\nm = 2\nk = 5*mm\n[body.b]\ndofs = y\nmass = m\n";
  EXPECT_TRUE(test::throws_with([&] { analysis::load_case(path, {}); }, {path, "line 6", "parameters.k", "'mm'"}));
  // An element parameter out of its domain: the connection's section header, with its line.
  const std::string bad = ::testing::TempDir() + "/vehicle_bad_element.ini";
  std::ofstream(bad) << "[model]\ntype = vehicle\n[parameters]\nV = 10\nm = 2\n[body.b]\ndofs = y\nmass = m\n"
                        "[connection.f]\nkind = jenkins\nz = y\nK = 5\npsi0 = 0\n";
  EXPECT_TRUE(test::throws_with([&] { analysis::load_case(bad, {}); }, {bad, "line 9: [connection.f]", "'psi0' = 0", "> 0"}));
}

TEST(VehicleModel, ALinearVerticalLocusHasNoFoldsOfItsOwn) {
  // Below flange contact the loaded car is linear: its DF limit cycles stand on the vertical
  // line V = linear critical speed (seed Fig. 4-5). Neither rounding flips along that line nor
  // the corner where the branch leaves it are folds: every fold is a turn of the flange branch,
  // and the first one lies below the line.
  auto c = analysis::load_hunting_case(case_path("freight_car_loaded.ini"));
  c.options.quiet = true;
  const auto r = analysis::trace_hunting(c.model, c.options);
  const auto folds = test::specials(r, "V", {core::SpecialKind::fold});
  ASSERT_GE(folds.size(), 1u);
  EXPECT_LT(folds[0].x, r.number("linear_critical_speed") - 1.0);
  for (const auto& f : folds) {
    EXPECT_GT(f.A, 0.028);  // beyond flange onset of the leading wheelset (0.03 ft at the axle)
    EXPECT_GT(std::fabs(f.x - r.number("linear_critical_speed")), 1.0);
  }
}

namespace {
// The friction car's DF locus from one start amplitude (its lowest fold and the branch's rows).
core::BranchRecord friction_locus(const std::vector<std::string>& sets) {
  auto c = analysis::load_hunting_case(case_path("freight_car_light_friction.ini"), sets);
  c.options.quiet = true;
  return analysis::trace_hunting(c.model, c.options);
}
}  // namespace

TEST(VehicleModel, FrictionLocusScalesWithTheFrictionLevel) {
  // Below flange contact every nonlinear element of cases/freight_car_light_friction.ini is a
  // series spring and slider whose breakout deflection psi0 is proportional to the friction
  // level, and a Jenkins element's describing function depends on A / psi0 only. Halving every
  // friction therefore maps each DF cycle onto one of half the amplitude at the same speed and
  // frequency (the flange, at 0.03 ft, is not reached on either side): the fold must move by
  // no more than its location tolerance and its amplitude must halve.
  const auto full = test::specials(friction_locus({"hunting.A_start=0.025"}), "V", {core::SpecialKind::fold});
  const auto half = test::specials(friction_locus({"friction=0.5", "hunting.A_start=0.0125"}), "V", {core::SpecialKind::fold});
  ASSERT_EQ(full.size(), 1u);
  ASSERT_EQ(half.size(), 1u);
  EXPECT_LT(full[0].A, 0.025);
  EXPECT_NEAR(half[0].x, full[0].x, 1e-7 * full[0].x);
  EXPECT_NEAR(half[0].w, full[0].w, 1e-7 * full[0].w);
  EXPECT_NEAR(half[0].A, 0.5 * full[0].A, 1e-6 * full[0].A);
}

TEST(VehicleModel, FrictionCarFlangeCycleIsAnOrbitOfTheExactModel) {
  // The stable DF cycle with the front truck on its flange at about 81 ft/s, checked against the
  // exact equations (SUNDIALS, stick-slip and flange events): started on the DF orbit, the
  // simulation settles on a periodic orbit, the front truck's half peak-to-peak within 1 % of the
  // DF's first-harmonic amplitude (-0.3 % measured), the rear truck's within 6 % (-3.7 %), the
  // frequency within 4 % (+2.5 %).
  auto c = analysis::load_case(case_path("freight_car_light_friction.ini"), {"hunting.A_start=0.025"});
  c.hunting->quiet = true;
  const auto r = analysis::trace_hunting(c.model, *c.hunting);
  const problems::LimitCycle lc(c.model, c.hunting->ref_dof);
  const core::Row* best = nullptr;
  for (const auto* p : r.points())
    if (p->spectrum.stable() && (!best || std::fabs(p->x(lc.ip()) - 81.0) < std::fabs(best->x(lc.ip()) - 81.0))) best = p;
  ASSERT_TRUE(best);
  const double V = best->x(lc.ip()), w = best->x(lc.iw());
  ASSERT_NEAR(V, 81.0, 1.0);
  const model::VectorXcd X = lc.X(best->x);
  const int tf = 0, tr = 3;  // y_TF, y_TR
  ASSERT_GT(std::abs(X(tf)), 0.03);  // on the flange
  model::Model m = c.model;
  m.set_parameter_value(V);
  simulation::HybridOde ode(m, c.sim.ode);
  simulation::SteadyOptions so;
  so.period = 2.0 * M_PI / w;
  so.max_periods = 200;
  const auto s = simulation::run_to_steady(ode, 0.0, ode.harmonic_state(X, w, 0.0), so);
  ASSERT_EQ(s.outcome, "periodic");
  EXPECT_NEAR(s.amplitude[tf], std::abs(X(tf)), 0.01 * std::abs(X(tf)));
  EXPECT_NEAR(s.amplitude[tr], std::abs(X(tr)), 0.06 * std::abs(X(tr)));
  EXPECT_NEAR(s.frequency, w, 0.04 * w);
}

TEST(VehicleModel, HollowTreadWithoutALinearModeHuntsOnItsFlange) {
  // The chapter-5 study's worn wheel (EN 15302 wheel I) at the wide gauge, 35000 lb (Table 5-2):
  // its rolling-radius slope is negative at the centre, so the linear model has no oscillatory
  // mode and no linear critical speed (the start failed with that before); the start takes the
  // quasi-linear mode at the start amplitude, and the locus lies at large amplitude (above 0.04
  // ft, where the tread's conicity has turned positive; flange contact at 0.0666 ft). (Started on
  // the DF cycle that Table 4-1 calls stable at 190.8 ft/s, the exact equations leave it and grow
  // past the contact table: README, chapter 5.)
  auto c = analysis::load_case(case_path("wheelset_chapter5.ini"),
                               {"wheelset.W=35000", "wheelset.a=2.395833", "wheelset.f11=2.636e6", "wheelset.f33=3.182e6",
                                "wheelset.geometry_set=wheel.profile=data/profiles/en15302_wheel_I.csv; track.gauge=1460.5",
                                "hunting.A_max=0.077667", "hunting.A_start=0.0621, 0.0660"});
  c.hunting->quiet = true;
  const auto r = analysis::trace_hunting(c.model, *c.hunting);
  EXPECT_FALSE(r.result("linear_critical_speed")->value.has_value());
  ASSERT_FALSE(r.points().empty());
  const problems::LimitCycle lc(c.model, c.hunting->ref_dof);
  for (const auto* p : r.points()) EXPECT_GT(p->x(lc.iA()), 0.04);
  // Its lowest cycle is where the locus reaches A_max, still falling: no critical speed.
  EXPECT_FALSE(r.result("nonlinear_critical_speed")->value.has_value());
  const double vc = r.number("lowest_cycle_speed");
  EXPECT_GT(vc, 20.0);
  EXPECT_LT(vc, 1000.0);
}

TEST(VehicleModel, ACriticalSpeedAboveTheLinearOneSaysWhyAndFrictionHoldsSmallMotions) {
  // The chapter-5 wheelset as the study had it before its table covered the wide gauge's flange
  // (new wheel, 57.5 in, 35000 lb, a +-12 mm table and A_max = 0.036 ft, below flange contact at
  // 20.3 mm): its lowest limit cycle lies above the linear critical speed, and the result says
  // why. The exact equations (SUNDIALS) confirm it: between the two speeds, where the friction-
  // free linear model is unstable, a start moving at 0.003 ft times the linear frequency
  // laterally and yawed by 1 mrad comes to rest, the lateral friction (5200 lb) holding it.
  auto c = analysis::load_case(case_path("wheelset_chapter5.ini"),
                               {"wheelset.geometry_set=track.gauge=1460.5; table.y_min=-12; table.y_max=12; table.points=241",
                                "wheelset.a=2.395833"});
  c.hunting->quiet = true;
  const auto r = analysis::trace_hunting(c.model, *c.hunting);
  const double lin = r.number("linear_critical_speed"), vc = r.number("lowest_cycle_speed");
  ASSERT_GT(vc, lin + 50.0);
  EXPECT_NE(r.result("lowest_cycle_speed")->note.find("friction holds small motions"), std::string::npos)
      << r.result("lowest_cycle_speed")->note;
  model::Model m = c.model;
  m.set_parameter_value(0.5 * (lin + vc));
  simulation::HybridOde ode(m, c.sim.ode);
  simulation::SteadyOptions so;
  const double w = 2 * M_PI * r.number("linear_frequency");
  so.period = 2 * M_PI / w;
  so.max_periods = 100;
  model::VectorXcd X = model::VectorXcd::Zero(m.n());
  X(0) = model::cplx(0.0, 0.003);  // y = 0, y' = 0.003 w
  X(1) = 0.001;              // psi
  const auto s = simulation::run_to_steady(ode, 0.0, ode.harmonic_state(X, w, 0.0), so);
  EXPECT_EQ(s.outcome, "decays") << 0.5 * (lin + vc) << " " << s.amplitude[0];
  // Without the friction the same start does not come to rest (the linear model is unstable there).
  auto free = analysis::load_case(case_path("wheelset_chapter5.ini"),
                                  {"wheelset.geometry_set=track.gauge=1460.5; table.y_min=-12; table.y_max=12; table.points=241",
                                   "wheelset.a=2.395833", "wheelset.F0y=0"});
  model::Model mf = free.model;
  mf.set_parameter_value(0.5 * (lin + vc));
  simulation::HybridOde odef(mf, free.sim.ode);
  EXPECT_NE(simulation::run_to_steady(odef, 0.0, odef.harmonic_state(X, w, 0.0), so).outcome, "decays");
}
