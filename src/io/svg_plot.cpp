#include "dfcont/io/svg_plot.hpp"

#include <algorithm>
#include <numeric>
#include <cmath>
#include <cstdio>
#include <limits>

namespace dfcont::io {

namespace {
constexpr double kBaseW = 760, kR = 28, kT = 44, kBottom = 60, kGap = 34, kPanelH1 = 376, kPanelHn = 230;
constexpr double kTick = 12, kSmall = 11, kTitle = 15;

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

std::string tick_label(double v) {
  char b[32];
  if (v == 0.0) return "0";
  const double a = std::fabs(v);
  if (a >= 1e5 || a < 1e-3) std::snprintf(b, sizeof b, "%.3g", v);
  else std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

struct Box {
  double x0, y0, x1, y1;
  bool overlaps(const Box& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
  bool contains(double x, double y) const { return x >= x0 && x <= x1 && y >= y0 && y <= y1; }
};

// Does the segment (ax, ay)-(bx, by) touch the box? (Liang-Barsky clipping.)
bool segment_hits(const Box& b, double ax, double ay, double bx, double by) {
  double t0 = 0.0, t1 = 1.0;
  const double dx = bx - ax, dy = by - ay;
  const double p[4] = {-dx, dx, -dy, dy}, q[4] = {ax - b.x0, b.x1 - ax, ay - b.y0, b.y1 - ay};
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) return false;
      continue;
    }
    const double t = q[i] / p[i];
    if (p[i] < 0.0) t0 = std::max(t0, t);
    else t1 = std::min(t1, t);
    if (t0 > t1) return false;
  }
  return true;
}

struct Pt {
  double x, y;
};
using Polyline = std::vector<Pt>;

// Consecutive points within a quarter pixel in x keep their first, lowest, highest and last:
// the drawing is the same, and a 10^7-sample history is not a 300 MB file.
Polyline thinned(const Polyline& line, double width_px) {
  if (static_cast<double>(line.size()) < 8.0 * width_px) return line;
  Polyline out;
  for (std::size_t i = 0; i < line.size();) {
    const double col = std::floor(4.0 * line[i].x);
    std::size_t j = i, lo = i, hi = i;
    for (; j < line.size() && std::floor(4.0 * line[j].x) == col; ++j) {
      if (line[j].y < line[lo].y) lo = j;
      if (line[j].y > line[hi].y) hi = j;
    }
    const std::size_t keep[4] = {i, std::min(lo, hi), std::max(lo, hi), j - 1};
    for (std::size_t n = 0; n < 4; ++n)
      if (n == 0 || keep[n] != keep[n - 1]) out.push_back(line[keep[n]]);
    i = j;
  }
  return out;
}

// A tick: its position (in axis units: log10 of the value on a log axis) and label.
struct Tick {
  double at;
  std::string text, exponent;  // "10" and "-5" for a decade on a log axis
  double width() const { return text_width(text, kTick) + (exponent.empty() ? 0.0 : text_width(exponent, 9)); }
  std::string svg() const {
    return escape(text) + (exponent.empty() ? "" : "<tspan dy=\"-6\" font-size=\"9\">" + escape(exponent) + "</tspan>");
  }
};

std::vector<Tick> ticks_of(double lo, double hi, bool log) {
  std::vector<Tick> t;
  if (!log) {
    for (double v : nice_ticks(lo, hi)) t.push_back({v, tick_label(v), ""});
    return t;
  }
  for (double e : decade_ticks(lo, hi)) {
    if (std::fabs(e - std::round(e)) < 1e-9) {
      const int k = static_cast<int>(std::lround(e));
      if (k == 0) t.push_back({e, "1", ""});
      else if (k == 1) t.push_back({e, "10", ""});
      else t.push_back({e, "10", std::to_string(k)});
    } else {
      t.push_back({e, tick_label(std::pow(10.0, e)), ""});
    }
  }
  return t;
}

// [lo, hi] of a set of values, padded by `pad` of its span; a (nearly) constant set gets a band.
struct Range {
  double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  void finish(double pad, bool log) {
    if (!std::isfinite(lo)) lo = 0.0, hi = 1.0;
    const double mag = std::max(std::fabs(lo), std::fabs(hi));
    if (hi - lo <= 1e-9 * mag || hi - lo < 1e-300) {
      const double half = log ? 0.5 : (mag > 0 ? 0.1 * mag : 0.5);
      lo -= half;
      hi += half;
    }
    const double d = pad * (hi - lo);
    lo -= d;
    hi += d;
  }
};

struct Legend {
  std::vector<const Series*> entries;
  Box box{};
  bool outside = false;
};

}  // namespace

double text_width(const std::string& text, double size) {
  std::size_t chars = 0;
  for (unsigned char c : text)
    if ((c & 0xC0) != 0x80) ++chars;  // UTF-8 continuation bytes are not characters
  return 0.64 * size * static_cast<double>(chars);
}

std::string axis_label(const std::string& quantity, const std::string& unit) {
  return unit.empty() ? quantity : quantity + " (" + unit + ")";
}

const std::string& palette(std::size_t i) {
  static const std::vector<std::string> colors = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e",
                                                  "#9467bd", "#8c564b", "#e377c2", "#17becf"};
  return colors[i % colors.size()];
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
  if (!(hi > lo)) return {lo};
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * mag >= raw) { step = m * mag; break; }
  std::vector<double> t;
  const double first = std::ceil(lo / step - 1e-9);
  for (int i = 0; i < 4 * target + 4; ++i) {  // bounded: round-off cannot make it loop forever
    const double v = (first + i) * step;
    if (v > hi + 1e-9 * step) break;
    t.push_back(std::fabs(v) < 1e-12 * step ? 0.0 : v);
  }
  return t;
}

std::vector<double> decade_ticks(double lo, double hi, int target) {
  std::vector<double> t;
  if (!(hi > lo)) return {lo};
  const double first = std::ceil(lo - 1e-9), last = std::floor(hi + 1e-9);
  if (last - first >= 2.0) {
    const double count = last - first + 1.0;
    const double step = std::max(1.0, std::ceil(count / target));
    for (double e = std::ceil(first / step) * step; e <= last + 1e-9; e += step) t.push_back(e);
    return t;
  }
  // Less than two decades in view: 1, 2, 5 times the powers of ten.
  for (double e = std::floor(lo); e <= hi; e += 1.0)
    for (double m : {1.0, 2.0, 5.0}) {
      const double v = e + std::log10(m);
      if (v >= lo - 1e-9 && v <= hi + 1e-9) t.push_back(v);
    }
  return t;
}

SvgPlot::SvgPlot(std::string title, std::string xlabel, std::string ylabel)
    : title_(std::move(title)), xlabel_(std::move(xlabel)), ylabels_{std::move(ylabel)} {}
int SvgPlot::add_panel(std::string ylabel) {
  ylabels_.push_back(std::move(ylabel));
  return static_cast<int>(ylabels_.size()) - 1;
}
SvgPlot& SvgPlot::add(Series s) { series_.push_back(std::move(s)); return *this; }
SvgPlot& SvgPlot::mark(Marker m) { marks_.push_back(std::move(m)); return *this; }
SvgPlot& SvgPlot::arrow(Arrow a) { arrows_.push_back(a); return *this; }
SvgPlot& SvgPlot::reference(RefLine r) { refs_.push_back(std::move(r)); return *this; }
SvgPlot& SvgPlot::log_x(bool on) { logx_ = on; return *this; }
SvgPlot& SvgPlot::log_y(bool on) { logy_ = on; return *this; }

std::string SvgPlot::str() const {
  const std::size_t P = ylabels_.size();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto fx = [&](double x) { return logx_ ? (x > 0 ? std::log10(x) : nan) : x; };
  auto fy = [&](double y) { return logy_ ? (y > 0 ? std::log10(y) : nan) : y; };
  auto panel_of = [&](int p) { return static_cast<std::size_t>(std::clamp(p, 0, static_cast<int>(P) - 1)); };

  // Ranges: x shared, y per panel.
  Range xr;
  std::vector<Range> yr(P);
  auto extend = [&](int panel, double x, double y) {
    const double tx = fx(x), ty = fy(y);
    if (!std::isfinite(tx) || !std::isfinite(ty)) return;
    xr.add(tx);
    yr[panel_of(panel)].add(ty);
  };
  for (const auto& s : series_)
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) extend(s.panel, s.x[i], s.y[i]);
  for (const auto& m : marks_) extend(m.panel, m.x, m.y);
  for (const auto& a : arrows_) extend(a.panel, a.x, a.y0), extend(a.panel, a.x, a.y1);
  for (const auto& r : refs_) xr.add(fx(r.x));
  xr.finish(0.02, logx_);
  for (auto& r : yr) r.finish(0.06, logy_);

  const std::vector<Tick> xt = ticks_of(xr.lo, xr.hi, logx_);
  std::vector<std::vector<Tick>> yt(P);
  double widest = 0.0;
  for (std::size_t p = 0; p < P; ++p) {
    yt[p] = ticks_of(yr[p].lo, yr[p].hi, logy_);
    for (const auto& t : yt[p]) widest = std::max(widest, t.width());
  }
  const double kL = std::max(70.0, 36.0 + widest + 8.0);
  const double pw = kBaseW - kL - kR, ph = P == 1 ? kPanelH1 : kPanelHn;
  const double H = kT + static_cast<double>(P) * ph + static_cast<double>(P - 1) * kGap + kBottom;
  auto top = [&](std::size_t p) { return kT + static_cast<double>(p) * (ph + kGap); };
  auto X = [&](double tx) { return kL + (tx - xr.lo) / (xr.hi - xr.lo) * pw; };
  auto Y = [&](std::size_t p, double ty) { return top(p) + (yr[p].hi - ty) / (yr[p].hi - yr[p].lo) * ph; };

  // Data in pixels, broken where a value cannot be drawn.
  std::vector<std::vector<Polyline>> lines(series_.size());
  for (std::size_t k = 0; k < series_.size(); ++k) {
    const Series& s = series_[k];
    Polyline cur;
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      const double tx = fx(s.x[i]), ty = fy(s.y[i]);
      if (!std::isfinite(tx) || !std::isfinite(ty)) {
        if (!cur.empty()) lines[k].push_back(s.markers ? cur : thinned(cur, pw)), cur.clear();
        continue;
      }
      cur.push_back({X(tx), Y(panel_of(s.panel), ty)});
    }
    if (!cur.empty()) lines[k].push_back(s.markers ? cur : thinned(cur, pw));
  }

  // Does a box in panel p cover anything drawn there (data, markers, arrows, reference lines,
  // the labels placed so far)?
  std::vector<std::pair<std::size_t, Box>> placed;  // labels: panel, box
  auto covers = [&](const Box& box, std::size_t p) {
    const Box near{box.x0 - 5, box.y0 - 5, box.x1 + 5, box.y1 + 5};
    for (std::size_t k = 0; k < series_.size(); ++k) {
      if (panel_of(series_[k].panel) != p) continue;
      for (const auto& line : lines[k]) {
        if (series_[k].markers || line.size() == 1) {
          for (const auto& q : line)
            if (near.contains(q.x, q.y)) return true;
          continue;
        }
        for (std::size_t i = 1; i < line.size(); ++i)
          if (segment_hits(box, line[i - 1].x, line[i - 1].y, line[i].x, line[i].y)) return true;
      }
    }
    for (const auto& m : marks_)
      if (panel_of(m.panel) == p && near.contains(X(fx(m.x)), Y(p, fy(m.y)))) return true;
    for (const auto& a : arrows_)
      if (panel_of(a.panel) == p && segment_hits(box, X(fx(a.x)), Y(p, fy(a.y0)), X(fx(a.x)), Y(p, fy(a.y1)))) return true;
    for (const auto& r : refs_) {
      const double px = X(fx(r.x));
      if (segment_hits(box, px, top(p), px, top(p) + ph)) return true;
    }
    for (const auto& [q, b] : placed)
      if (q == p && b.overlaps(box)) return true;
    return false;
  };
  auto inside = [&](const Box& b, std::size_t p) {
    return b.x0 >= kL + 2 && b.x1 <= kL + pw - 2 && b.y0 >= top(p) + 2 && b.y1 <= top(p) + ph - 2;
  };

  // Reference line labels at the top, right of the line (left near the right edge).
  std::vector<Box> ref_boxes;
  for (const auto& r : refs_) {
    const double px = X(fx(r.x)), w = text_width(r.label, kSmall);
    const bool left = px + 4 + w > kL + pw - 2;
    ref_boxes.push_back({left ? px - 4 - w : px + 4, top(0) + 2, left ? px - 4 : px + 4 + w, top(0) + 6 + kSmall});
    placed.push_back({0, ref_boxes.back()});
  }
  // Marker labels: the first of above-right, below-right, above-left, below-left (near, then
  // farther) that stays in the panel and covers nothing; else one clear of the other labels;
  // else none (a crowded plot keeps its markers, the outputs list every special point).
  struct Label {
    double x, y;
    bool shown = true;
  };
  std::vector<Label> mlabels;
  for (const auto& m : marks_) {
    const std::size_t p = panel_of(m.panel);
    const double px = X(fx(m.x)), py = Y(p, fy(m.y)), w = text_width(m.label, kSmall);
    std::vector<Box> options;
    for (double d : {6.0, 20.0, 36.0, 52.0, 68.0})
      for (const Box& o : {Box{px + 6, py - d - kSmall, px + 6 + w, py - d + 3}, Box{px + 6, py + d, px + 6 + w, py + d + 3 + kSmall},
                           Box{px - 6 - w, py - d - kSmall, px - 6, py - d + 3}, Box{px - 6 - w, py + d, px - 6, py + d + 3 + kSmall}})
        options.push_back(o);
    Box best = options[0];
    bool found = false;
    for (const Box& o : options)
      if (inside(o, p) && !covers(o, p)) { best = o, found = true; break; }
    auto on_label = [&](const Box& b) {
      return std::any_of(placed.begin(), placed.end(), [&](const auto& q) { return q.first == p && q.second.overlaps(b); });
    };
    for (const Box& o : options)
      if (!found && inside(o, p) && !on_label(o)) best = o, found = true;
    if (found && !m.label.empty()) placed.push_back({p, best});
    mlabels.push_back({best.x0, best.y1 - 3, found});
  }

  // Legends: an inside corner that covers nothing, else the free place nearest the top right,
  // else outside on the right.
  std::vector<Legend> legends(P);
  for (const auto& s : series_)
    if (!s.label.empty()) legends[panel_of(s.panel)].entries.push_back(&s);
  double outside_w = 0.0;
  for (std::size_t p = 0; p < P; ++p) {
    Legend& L = legends[p];
    if (L.entries.empty()) continue;
    double w = 0.0;
    for (const Series* s : L.entries) w = std::max(w, text_width(s->label, kTick));
    w += 44.0;
    const double h = 8.0 + 16.0 * static_cast<double>(L.entries.size());
    const double l = kL + 6, r = kL + pw - 6 - w, t = top(p) + 6, b = top(p) + ph - 6 - h;
    std::vector<Box> options = {{r, t, r + w, t + h}, {l, t, l + w, t + h}, {r, b, r + w, b + h}, {l, b, l + w, b + h}};
    for (double y = t; y <= b; y += 12)
      for (double x = r; x >= l; x -= 12) options.push_back({x, y, x + w, y + h});
    L.outside = true;
    for (const Box& c : options)
      if (!covers(c, p)) {
        L.box = c, L.outside = false;
        break;
      }
    if (L.outside) {
      L.box = {kL + pw + 14, top(p), kL + pw + 14 + w, top(p) + h};
      outside_w = std::max(outside_w, w + 20);
    }
  }
  const double W = kBaseW + outside_w;

  std::string o = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + num(W) + "\" height=\"" + num(H) +
                  "\" viewBox=\"0 0 " + num(W) + " " + num(H) +
                  "\" font-family=\"DejaVu Sans, sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  // A long title (an overlay of many results) shrinks to fit the canvas.
  const double title_size = std::max(8.0, std::min(kTitle, kTitle * (W - 24) / std::max(1.0, text_width(title_, kTitle))));
  o += "<text class=\"title\" x=\"" + num(W / 2) + "\" y=\"26\" text-anchor=\"middle\" font-size=\"" + num(title_size) +
       "\">" + escape(title_) + "</text>\n";
  o += "<defs><marker id=\"ah\" markerWidth=\"8\" markerHeight=\"8\" refX=\"4\" refY=\"4\" orient=\"auto\"><path d=\"M0,0 L8,4 L0,8 z\" fill=\"black\"/></marker>\n";
  for (std::size_t p = 0; p < P; ++p)
    o += "<clipPath id=\"area" + std::to_string(p) + "\"><rect x=\"" + num(kL) + "\" y=\"" + num(top(p)) + "\" width=\"" +
         num(pw) + "\" height=\"" + num(ph) + "\"/></clipPath>\n";
  o += "</defs>\n";
  for (std::size_t p = 0; p < P; ++p) {
    const double t0 = top(p), t1 = top(p) + ph;
    for (const auto& t : xt)
      o += "<line x1=\"" + num(X(t.at)) + "\" y1=\"" + num(t0) + "\" x2=\"" + num(X(t.at)) + "\" y2=\"" + num(t1) +
           "\" stroke=\"#e5e5e5\"/>\n";
    for (const auto& t : yt[p]) {
      const double py = Y(p, t.at);
      o += "<line x1=\"" + num(kL) + "\" y1=\"" + num(py) + "\" x2=\"" + num(kL + pw) + "\" y2=\"" + num(py) +
           "\" stroke=\"#e5e5e5\"/>\n";
      o += "<text class=\"tick\" x=\"" + num(kL - 6) + "\" y=\"" + num(py + 4) + "\" text-anchor=\"end\">" + t.svg() + "</text>\n";
    }
    o += "<rect class=\"frame\" x=\"" + num(kL) + "\" y=\"" + num(t0) + "\" width=\"" + num(pw) + "\" height=\"" + num(ph) +
         "\" fill=\"none\" stroke=\"black\"/>\n";
    o += "<text class=\"axis-label\" transform=\"translate(18," + num(t0 + ph / 2) + ") rotate(-90)\" text-anchor=\"middle\">" +
         escape(ylabels_[p]) + "</text>\n";
  }
  const double bottom = top(P - 1) + ph;
  for (const auto& t : xt) {
    const double px = X(t.at), half = t.width() / 2;
    const std::string anchor = px + half > W - 2 ? "end" : px - half < 2 ? "start" : "middle";
    o += "<text class=\"tick\" x=\"" + num(px) + "\" y=\"" + num(bottom + 18) + "\" text-anchor=\"" + anchor + "\">" + t.svg() +
         "</text>\n";
  }
  o += "<text class=\"axis-label\" x=\"" + num(kL + pw / 2) + "\" y=\"" + num(H - 16) + "\" text-anchor=\"middle\">" +
       escape(xlabel_) + "</text>\n";

  for (std::size_t p = 0; p < P; ++p) {
    o += "<g clip-path=\"url(#area" + std::to_string(p) + ")\">\n";
    for (std::size_t i = 0; i < refs_.size(); ++i) {
      const double px = X(fx(refs_[i].x));
      o += "<line class=\"reference\" x1=\"" + num(px) + "\" y1=\"" + num(top(p)) + "\" x2=\"" + num(px) + "\" y2=\"" +
           num(top(p) + ph) + "\" stroke=\"#555555\" stroke-width=\"1\" stroke-dasharray=\"2,3\"/>\n";
    }
    // Dashed (unstable) lines first: a solid line that runs along one stays visible on top.
    std::vector<std::size_t> order(series_.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_partition(order.begin(), order.end(), [&](std::size_t k) { return series_[k].dashed; });
    for (std::size_t k : order) {
      const Series& s = series_[k];
      if (panel_of(s.panel) != p) continue;
      for (const auto& line : lines[k]) {
        if (s.markers) {
          for (const auto& q : line)
            o += "<circle class=\"data\" cx=\"" + num(q.x) + "\" cy=\"" + num(q.y) + "\" r=\"3.5\" fill=\"none\" stroke=\"" +
                 s.color + "\" stroke-width=\"1.5\"/>\n";
          continue;
        }
        std::string d;
        for (std::size_t i = 0; i < line.size(); ++i) d += (i ? " L" : "M") + num(line[i].x) + "," + num(line[i].y);
        if (line.size() == 1) d += " l0.01,0";  // a single point still shows with round caps
        o += "<path class=\"data\" d=\"" + d + "\" fill=\"none\" stroke=\"" + s.color +
             "\" stroke-width=\"1.8\" stroke-linecap=\"round\"" + (s.dashed ? " stroke-dasharray=\"6,4\"" : "") + "/>\n";
      }
    }
    for (const auto& a : arrows_)
      if (panel_of(a.panel) == p)
        o += "<line x1=\"" + num(X(fx(a.x))) + "\" y1=\"" + num(Y(p, fy(a.y0))) + "\" x2=\"" + num(X(fx(a.x))) + "\" y2=\"" +
             num(Y(p, fy(a.y1))) + "\" stroke=\"black\" stroke-width=\"1.2\" marker-end=\"url(#ah)\"/>\n";
    for (const auto& m : marks_)
      if (panel_of(m.panel) == p)
        o += "<circle class=\"marker\" cx=\"" + num(X(fx(m.x))) + "\" cy=\"" + num(Y(p, fy(m.y))) + "\" r=\"4\" fill=\"black\"/>\n";
    o += "</g>\n";
  }
  int unlabelled = 0;
  for (std::size_t i = 0; i < marks_.size(); ++i) {
    if (marks_[i].label.empty()) continue;
    if (!mlabels[i].shown) {
      ++unlabelled;
      continue;
    }
    o += "<text class=\"marker-label\" x=\"" + num(mlabels[i].x) + "\" y=\"" + num(mlabels[i].y) +
         "\" font-size=\"11\">" + escape(marks_[i].label) + "</text>\n";
  }
  if (unlabelled > 0)
    o += "<text class=\"note\" x=\"6\" y=\"" + num(H - 4) + "\" font-size=\"10\" fill=\"#555555\">" +
         std::to_string(unlabelled) + " more special point" + (unlabelled > 1 ? "s" : "") +
         " without a label (no room): every one is in the outputs</text>\n";
  for (std::size_t i = 0; i < refs_.size(); ++i)
    o += "<text class=\"marker-label\" x=\"" + num(ref_boxes[i].x0) + "\" y=\"" + num(ref_boxes[i].y1 - 3) +
         "\" font-size=\"11\" fill=\"#333333\">" + escape(refs_[i].label) + "</text>\n";
  for (const auto& L : legends) {
    if (L.entries.empty()) continue;
    const Box& b = L.box;
    o += "<rect class=\"legend\" x=\"" + num(b.x0) + "\" y=\"" + num(b.y0) + "\" width=\"" + num(b.x1 - b.x0) + "\" height=\"" +
         num(b.y1 - b.y0) + "\" fill=\"white\" stroke=\"#bbbbbb\"/>\n";
    double ly = b.y0 + 16;
    for (const Series* s : L.entries) {
      const double lx = b.x0 + 8;
      if (s->markers)
        o += "<circle cx=\"" + num(lx + 12) + "\" cy=\"" + num(ly - 4) + "\" r=\"3.5\" fill=\"none\" stroke=\"" + s->color + "\"/>\n";
      else
        o += "<line x1=\"" + num(lx) + "\" y1=\"" + num(ly - 4) + "\" x2=\"" + num(lx + 24) + "\" y2=\"" + num(ly - 4) +
             "\" stroke=\"" + s->color + "\" stroke-width=\"1.8\"" + (s->dashed ? " stroke-dasharray=\"6,4\"" : "") + "/>\n";
      o += "<text class=\"legend-entry\" x=\"" + num(lx + 30) + "\" y=\"" + num(ly) + "\">" + escape(s->label) + "</text>\n";
      ly += 16;
    }
  }
  o += "</svg>\n";
  return o;
}

void add_stability_runs(SvgPlot& plot, const std::vector<CurvePoint>& pts, const std::string& stable_label,
                        const std::string& unstable_label, const std::string& stable_color,
                        const std::string& unstable_color, int panel) {
  bool labelled_s = false, labelled_u = false;
  for (std::size_t i = 0; i < pts.size();) {
    Series s;
    s.panel = panel;
    const bool st = pts[i].stable;
    const int br = pts[i].branch;
    s.color = st ? (stable_color.empty() ? palette(0) : stable_color)
                 : (unstable_color.empty() ? palette(1) : unstable_color);
    s.dashed = !st;
    if (i > 0 && pts[i - 1].branch == br) s.x.push_back(pts[i - 1].x), s.y.push_back(pts[i - 1].y);
    for (; i < pts.size() && pts[i].branch == br && pts[i].stable == st; ++i) {
      s.x.push_back(pts[i].x);
      s.y.push_back(pts[i].y);
    }
    if (st && !labelled_s) s.label = stable_label, labelled_s = true;
    if (!st && !labelled_u) s.label = unstable_label, labelled_u = true;
    plot.add(s);
  }
}

}  // namespace dfcont::io
