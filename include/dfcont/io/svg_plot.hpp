#pragma once
// A small, dependency-free SVG plot fit for a report: one or more panels stacked over a shared x
// axis (one per unit), true logarithmic axes with decade ticks, a legend placed where it covers no
// data (an inside corner, else outside on the right), labelled markers and reference lines.
// Elements carry classes (data, legend, tick, axis-label, marker-label) so tests can check them.
#include <string>
#include <vector>

namespace dfcont::io {

struct Series {
  std::vector<double> x, y;
  std::string label;
  std::string color = "#1f77b4";
  bool dashed = false;
  bool markers = false;  // points only, no line
  int panel = 0;
};

struct Marker {
  double x, y;
  std::string label;
  int panel = 0;
};

struct Arrow {
  double x, y0, y1;  // vertical arrow from (x, y0) to (x, y1)
  int panel = 0;
};

// A vertical reference line through every panel (the linear critical speed), labelled at the top.
struct RefLine {
  double x;
  std::string label;
};

class SvgPlot {
 public:
  SvgPlot(std::string title, std::string xlabel, std::string ylabel);
  // Adds a panel below the others with its own y axis; returns its index (the first is 0).
  int add_panel(std::string ylabel);
  SvgPlot& add(Series s);
  SvgPlot& mark(Marker m);
  SvgPlot& arrow(Arrow a);
  SvgPlot& reference(RefLine r);
  SvgPlot& log_x(bool on = true);
  SvgPlot& log_y(bool on = true);  // every panel
  std::string str() const;

 private:
  std::string title_, xlabel_;
  std::vector<std::string> ylabels_;
  std::vector<Series> series_;
  std::vector<Marker> marks_;
  std::vector<Arrow> arrows_;
  std::vector<RefLine> refs_;
  bool logx_ = false, logy_ = false;
};

// "Nice" tick positions covering [lo, hi].
std::vector<double> nice_ticks(double lo, double hi, int target = 6);
// Decades (powers of ten, as exponents) covering [lo, hi] in log10 units, at most about `target`.
std::vector<double> decade_ticks(double lo, double hi, int target = 8);
// Width in pixels of `text` in the plot's sans-serif font at `size` px (an estimate that errs wide).
double text_width(const std::string& text, double size);

// Colours for successive series.
const std::string& palette(std::size_t i);

// A solution curve drawn in runs of equal stability: stable solid, unstable dashed, each run
// joined to the previous point of the same branch. Labels the first run of each kind.
struct CurvePoint {
  int branch;
  double x, y;
  bool stable;
};
// Runs of stable (solid) and unstable (dashed) points; colours default to the palette's first two.
void add_stability_runs(SvgPlot& plot, const std::vector<CurvePoint>& pts, const std::string& stable_label,
                        const std::string& unstable_label, const std::string& stable_color = "",
                        const std::string& unstable_color = "", int panel = 0);

// "name (unit)", or the name alone when the unit is empty.
std::string axis_label(const std::string& quantity, const std::string& unit);

}  // namespace dfcont::io
