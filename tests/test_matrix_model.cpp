// The generic matrix model: entry parser, and the same vehicle written as a case-file matrix
// model and as a built-in C++ model (seed 2-15/2-16) giving the same matrices and locus.
#include "dfcont/analysis/hunting.hpp"
#include "dfcont/models/builtin_models.hpp"
#include "dfcont/models/matrix_model.hpp"
#include "test_util.hpp"

using namespace dfcont;

namespace {
std::string case_path(const std::string& name) { return std::string(DFCONT_SOURCE_DIR) + "/cases/" + name; }

void expect_affine(const std::string& text, double c0, double cp, double cinv) {
  const auto a = models::parse_affine(text, "V", "test");
  EXPECT_DOUBLE_EQ(a.c0, c0) << text;
  EXPECT_DOUBLE_EQ(a.cp, cp) << text;
  EXPECT_DOUBLE_EQ(a.cinv, cinv) << text;
}

// A one-DOF matrix model from overrides only (no file).
model::Model one_dof(const std::vector<std::string>& extra) {
  return test::model_from_sets({"model.type=matrix", "model.V=10", "matrix.dofs=y", "matrix.M=1"}, extra);
}
}  // namespace

TEST(MatrixModel, AffineEntries) {
  expect_affine("6e6/V", 0, 0, 6e6);
  expect_affine("-2*3e6", -6e6, 0, 0);
  expect_affine("1e3 + 0.5*V - 2e4/V", 1e3, 0.5, -2e4);
  expect_affine("V", 0, 1, 0);
  expect_affine("-1/V + 2.5e-3*V/2", 0, 1.25e-3, -1);
  expect_affine("3*V/V", 3, 0, 0);
  expect_affine("2*3e6*2.5*0.05/1.75", 2 * 3e6 * 2.5 * 0.05 / 1.75, 0, 0);
}

TEST(MatrixModel, MalformedEntriesNameTheText) {
  EXPECT_TRUE(test::throws_with([] { models::parse_affine("V*V", "V", "key 'K'"); }, {"key 'K'", "V*V", "V^2"}));
  EXPECT_TRUE(test::throws_with([] { models::parse_affine("3/V/V", "V", "k"); }, {"V^-2"}));
  EXPECT_TRUE(test::throws_with([] { models::parse_affine("2*W", "V", "k"); }, {"'W'", "only symbol"}));
  EXPECT_TRUE(test::throws_with([] { models::parse_affine("", "V", "k"); }, {"empty"}));
  EXPECT_TRUE(test::throws_with([] { models::parse_affine("2 3", "V", "k"); }, {"'2 3'", "position 3"}));
  EXPECT_TRUE(test::throws_with([] { models::parse_affine("1/0", "V", "k"); }, {"not finite"}));
  EXPECT_TRUE(test::throws_with([] { models::parse_affine("2*", "V", "k"); }, {"expects a number"}));
}

TEST(MatrixModel, SameWheelsetAsTheBuiltInModel) {
  // Independent source: the C++ model of seed 2-15/2-16 (models/builtin_models.cpp).
  auto a = analysis::load_hunting_case(case_path("matrix_wheelset.ini"));
  auto b = analysis::load_hunting_case(case_path("wheelset_deadband.ini"));
  ASSERT_EQ(a.model.elements.size(), b.model.elements.size());
  for (double V : {40.0, 131.0, 500.0}) {
    const auto ma = a.model.at(V), mb = b.model.at(V);
    EXPECT_LE((ma.M - mb.M).norm(), 1e-12 * mb.M.norm());
    EXPECT_LE((ma.C - mb.C).norm(), 1e-12 * mb.C.norm());
    EXPECT_LE((ma.K - mb.K).norm(), 1e-12 * mb.K.norm());
  }
  a.options.quiet = b.options.quiet = true;
  const auto ra = analysis::trace_hunting(a.model, a.options);
  const auto rb = analysis::trace_hunting(b.model, b.options);
  EXPECT_TRUE(test::near_rel(ra.number("linear_critical_speed"), 126.3, 5e-4));  // Table 2-1
  const auto fa = test::specials(ra, "V", {core::SpecialKind::fold}), fb = test::specials(rb, "V", {core::SpecialKind::fold});
  ASSERT_EQ(fa.size(), fb.size());
  for (std::size_t i = 0; i < fa.size(); ++i) EXPECT_TRUE(test::near_rel(fa[i].x, fb[i].x, 1e-9));
  EXPECT_TRUE(test::near_rel(ra.number("nonlinear_critical_speed"), rb.number("nonlinear_critical_speed"), 1e-9));
}

TEST(MatrixModel, RayleighInAnotherParameter) {
  // Seed 3-48 closed form: y' amplitude sqrt(4/(3 alpha)), w = 1, here with parameter zeta.
  io::CaseConfig cfg("", {"model.type=matrix", "model.zeta=0.2", "matrix.parameter=zeta", "matrix.dofs=y",
                          "matrix.M=1", "matrix.K=1", "matrix.C=-2*zeta", "element.c.kind=cubic", "element.c.d=1",
                          "element.c.b=2*zeta", "element.c.beta=0.5"});
  auto m = models::build_model(cfg);
  cfg.finish();
  analysis::HuntingOptions o;
  o.p_min = 0.05;
  o.p_max = 0.5;
  o.A_max = 10;
  o.A_start = {1.5};
  o.p_start = 0.2;
  o.quiet = true;
  const auto r = analysis::trace_hunting(m, o);
  const auto P = test::points(r, "zeta");
  ASSERT_GT(P.size(), 5u);
  for (const auto& p : P) EXPECT_TRUE(test::near_rel(p.A * p.w, std::sqrt(4.0 / 1.5), 1e-10));
}

TEST(MatrixModel, BadInputNamesKeyAndValue) {
  EXPECT_TRUE(test::throws_with([] { one_dof({"matrix.K=1, 2"}); }, {"matrix.K", "2 entries", "1 expected"}));
  EXPECT_TRUE(test::throws_with([] { one_dof({"matrix.C=1/W"}); }, {"matrix.C", "'W'"}));
  EXPECT_TRUE(test::throws_with([] { one_dof({"element.e.kind=cubic", "element.e.c=1", "element.e.beta=1"}); },
                                {"[element.e]", "missing key 'b'"}));
  EXPECT_TRUE(test::throws_with(
      [] { one_dof({"element.e.kind=cubic", "element.e.c=1", "element.e.b=1", "element.e.beta=1", "element.e.bta=2"}); },
      {"[element.e]", "bta"}));
  EXPECT_TRUE(test::throws_with([] { one_dof({"element.e.kind=cubc", "element.e.b=1"}); }, {"cubc"}));
  EXPECT_TRUE(test::throws_with([] { one_dof({"matrix.M=-1"}); }, {"mass", "must be > 0"}));
  EXPECT_TRUE(test::throws_with(
      [] {
        io::CaseConfig cfg("", {"model.type=matrix", "model.V=1", "matrix.dofs=a, b", "matrix.M=1, 1; 0, 1"});
        models::build_model(cfg);
      },
      {"not symmetric"}));
}
