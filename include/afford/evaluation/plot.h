// afford/evaluation/plot.h — line plots as self-contained SVG documents, the
// one plotting routine of the experiments (`afford eval synthetic`,
// `afford eval kitchen`): side-by-side panels sharing one x axis, one
// polyline per series in every panel, a legend on the right.
#pragma once

#include <string>
#include <vector>

namespace afford::evaluation::plot {

struct Panel {
  std::string title;   // above the panel, e.g. "mean F1"
  double y_top = 1.0;  // y axis from 0 to y_top (values above are clipped)
};

struct Series {
  std::string label;   // legend text
  int color = 0;       // index into a fixed 8-colour palette
  int dash = 0;        // index into 4 dash patterns (0: solid)
  std::vector<double> x;               // (n) shared by every panel
  std::vector<std::vector<double>> y;  // (panels) × (n)
};

struct Figure {
  std::string title;    // top line
  std::string x_label;  // below every panel
  std::vector<Panel> panels;
  std::vector<Series> series;
  std::vector<double> x_ticks;  // labelled ticks (empty: the first series' x, at most ~10)
};

// The smallest multiple of `step` that is ≥ v (and ≥ step): a round axis top.
double RoundTop(double v, double step);

std::string ToSvg(const Figure& figure);

}  // namespace afford::evaluation::plot
