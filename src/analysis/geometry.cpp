#include "dfcont/analysis/geometry.hpp"

#include <algorithm>
#include <cmath>

#include "dfcont/analysis/conicity.hpp"
#include "dfcont/elements/tabulated.hpp"
#include "dfcont/error.hpp"

namespace dfcont::analysis {

namespace {

constexpr double kJump = 1.0;  // mm: a contact moving more than this between rows has jumped
constexpr double kFlange = 1.0471975511965976;  // rad (60 degrees): a contact this steep is on the flange

std::optional<double> given(double v) { return std::isnan(v) ? std::nullopt : std::optional<double>(v); }

core::BranchRecord table_record(const geometry::TrackCase& c, const std::vector<geometry::ContactState>& st,
                                const std::string& name) {
  const std::string& u = c.unit;
  const double k = geometry::per_mm(u, "unit");
  core::BranchRecord r;
  r.analysis = "geometry";
  r.model = name;
  r.units = u + ", rad";
  r.table = "geometry";
  r.plot_file = "geometry";
  r.tolerance = 1e-9;  // mm: the two wheels' gaps equal at the roll found
  r.columns = {{"y", u},          {"dr", u},           {"ddelta", "rad"},    {"phi", "rad"},
               {"r_left", u},     {"r_right", u},      {"wheel_y_left", u},  {"wheel_y_right", u},
               {"rail_y_left", u}, {"rail_y_right", u}, {"delta_left", "rad"}, {"delta_right", "rad"},
               {"fy_per_W", ""},  {"points_left", ""}, {"points_right", ""}, {"jump_left", u},
               {"jump_right", u}, {"yaw", "rad"},      {"x_left", u},        {"x_right", u}};
  r.plot = {"Rolling-radius difference: " + c.description, "y", "dr", {}, false, false, "", "", {}};
  int jumps = 0, two_point = 0;
  double flange_y = std::nan(""), first_jump = std::nan("");
  for (std::size_t i = 0; i < st.size(); ++i) {
    const auto& s = st[i];
    const double jl = i ? s.left.wheel_y - st[i - 1].left.wheel_y : 0.0;
    const double jr = i ? s.right.wheel_y - st[i - 1].right.wheel_y : 0.0;
    const bool jumped = std::fabs(jl) > kJump || std::fabs(jr) > kJump;
    jumps += jumped;
    two_point += s.left.points > 1 || s.right.points > 1;
    if (std::isnan(first_jump) && jumped && s.y > 0.0) first_jump = k * s.y;
    // Flange contact: the left contact on the flange flank (contact angle above 60 degrees).
    if (std::isnan(flange_y) && s.y > 0.0 && s.left.angle > kFlange) flange_y = k * s.y;
    // Lateral force of both contacts per unit axle load, equal vertical wheel loads W/2.
    const double fy = 0.5 * (std::tan(s.left.track_angle) - std::tan(s.right.track_angle));
    core::Row row;
    row.values = {k * s.y,        k * s.dr(),           s.left.angle - s.right.angle, s.roll,
                  k * s.left.radius, k * s.right.radius, k * s.left.wheel_y,           k * s.right.wheel_y,
                  k * s.left.rail_y, k * s.right.rail_y, s.left.angle,                 s.right.angle,
                  fy,             double(s.left.points), double(s.right.points),      jumped ? k * jl : 0.0,
                  jumped ? k * jr : 0.0, s.yaw, k * s.left.x, k * s.right.x};
    row.residual = s.residual;
    r.rows.push_back(std::move(row));
  }
  core::BranchInfo b;
  b.description = c.description;
  b.rows = r.rows.size();
  b.stop_reason = "every lateral displacement of the table solved";
  r.branches.push_back(b);
  r.set("contact_jumps", jumps, "", "rows where a contact point moves more than " + fmt(kJump) + " mm");
  r.set("two_point_rows", two_point, "", "rows with a second contact within " + fmt(c.setup.two_point_tol) + " mm");
  r.set("first_jump_y", given(first_jump), u,
        std::isnan(first_jump) ? "no contact jump at y > 0" : "first y > 0 at which a contact point jumps");
  r.set("flange_contact_y", given(flange_y), u,
        std::isnan(flange_y) ? "no flange contact within the table" : "first y with the left contact angle above 60 degrees");
  return r;
}

// 3-15..3-19 of the table, by the tabulated element's exact SIDF (linear between the points).
core::BranchRecord df_record(const geometry::TrackCase& c, const std::vector<geometry::ContactState>& st,
                             const std::string& name) {
  const double a = 0.5 * c.setup.flange_back + c.setup.tape_offset;  // half the nominal contact spacing, mm
  std::vector<double> y, half_dr, half_dd, phi;
  for (const auto& s : st)
    y.push_back(s.y), half_dr.push_back(0.5 * s.dr()), half_dd.push_back(0.5 * (s.left.angle - s.right.angle)),
        phi.push_back(s.roll);
  auto law = [&](const std::vector<double>& f) {
    return elements::Tabulated("df", "wheelrail", y, f, elements::Interp::linear, elements::Extrap::linear, name);
  };
  const auto L = law(half_dr), D = law(half_dd), P = law(phi);
  core::BranchRecord r;
  r.analysis = "geometry_df";
  r.model = name;
  r.units = "mm";
  r.table = "describing_functions";
  r.summary = "describing_functions";
  r.plot_file = "describing_functions";
  r.columns = {{"A", c.unit}, {"lambda", ""}, {"Delta1_over_a", ""}, {"a1_over_a", ""}, {"Kg_over_W", ""}};
  r.plot = {"Describing functions of the geometry (seed 3-15..3-19): " + c.description, "A", "lambda",
            {"Delta1_over_a", "a1_over_a", "Kg_over_W"}, false, false, "", "gain", {}};
  const double k = geometry::per_mm(c.unit, "unit");
  const double Amax = 0.98 * std::min(-y.front(), y.back());
  if (!(Amax > 0.0)) throw Error(name + ": the table must span y = 0 for its describing functions");
  for (int i = 1; i <= 98; ++i) {
    const double A = Amax * i / 98.0;
    const double l = L.sidf(A, 1.0).real(), d = D.sidf(A, 1.0).real(), p = P.sidf(A, 1.0).real();
    core::Row row;
    row.values = {k * A, l, d, p, d + p};  // Delta1/a, a1/a and K_g/W = (a1 + Delta1)/a
    r.rows.push_back(std::move(row));
  }
  core::BranchInfo b;
  b.description = "sinusoidal describing functions, amplitudes inside the table (a = " + fmt(a) + " mm)";
  b.rows = r.rows.size();
  b.stop_reason = "every amplitude computed";
  r.branches.push_back(b);
  r.set("lambda_small_amplitude", r.rows.front().values[1], "", "lambda at the smallest amplitude");
  return r;
}

}  // namespace

GeometryRecords geometry_records(const geometry::TrackCase& c, const std::string& name) {
  const geometry::ContactGeometry g(c.setup);
  const auto st = g.table(c.y);
  GeometryRecords out;
  out.table = table_record(c, st, name);
  std::vector<double> y, dr;
  for (const auto& s : st) y.push_back(s.y), dr.push_back(s.dr());
  ConicityOptions o;
  o.unit = "mm";
  o.amplitudes = c.amplitudes;
  out.conicity = conicity_record(y, dr, name, o);
  out.conicity.analysis = "geometry_conicity";
  out.conicity.summary = "conicity";
  out.conicity.plot.title = "Equivalent conicity (EN 15302): " + c.description;
  out.dfs = df_record(c, st, name);
  return out;
}

std::vector<std::string> profile_files(const geometry::TrackCase& c) {
  std::vector<std::string> files;
  for (const auto& p : {c.setup.wheel_left.source, c.setup.wheel_right.source, c.setup.rail_left.source})
    if (p.find(".csv") != std::string::npos && std::find(files.begin(), files.end(), p) == files.end()) files.push_back(p);
  return files;
}

}  // namespace dfcont::analysis
