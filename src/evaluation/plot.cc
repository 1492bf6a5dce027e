// SVG line plots (plot.h).
#include "afford/evaluation/plot.h"

#include <algorithm>
#include <cstdio>

namespace afford::evaluation::plot {

double RoundTop(double v, double step) {
  double top = step;
  while (top < v) top += step;
  return top;
}

namespace {

const char* const kColors[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728",
                               "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};
const char* const kDash[] = {"", "6,3", "2,2", "8,3,2,3"};
constexpr int kPanelW = 340, kPanelH = 260, kLeft = 60, kTop = 50, kGap = 70, kLegendW = 190;

std::string DashAttr(int dash) {
  const char* d = kDash[dash % 4];
  return d[0] ? std::string(" stroke-dasharray=\"") + d + "\"" : std::string();
}

void Panels(const Figure& f, double x_min, double x_max, std::string* s) {
  char buf[512];
  std::vector<double> ticks = f.x_ticks;
  if (ticks.empty() && !f.series.empty()) {
    const auto& x = f.series[0].x;
    const std::size_t step = std::max<std::size_t>(1, (x.size() + 9) / 10);
    for (std::size_t i = 0; i < x.size(); i += step) ticks.push_back(x[i]);
  }
  for (std::size_t p = 0; p < f.panels.size(); ++p) {
    const int x0 = kLeft + static_cast<int>(p) * (kPanelW + kGap), y0 = kTop;
    const double top = f.panels[p].y_top;
    auto X = [&](double x) { return x0 + (x - x_min) / (x_max - x_min) * kPanelW; };
    auto Y = [&](double v) { return y0 + kPanelH - v / top * kPanelH; };
    std::snprintf(buf, sizeof buf,
                  "<rect x=\"%d\" y=\"%d\" width=\"%d\" height=\"%d\" fill=\"none\" stroke=\"black\"/>\n"
                  "<text x=\"%d\" y=\"%d\" text-anchor=\"middle\">%s</text>\n"
                  "<text x=\"%d\" y=\"%d\" text-anchor=\"middle\">%s</text>\n",
                  x0, y0, kPanelW, kPanelH, x0 + kPanelW / 2, y0 - 8, f.panels[p].title.c_str(),
                  x0 + kPanelW / 2, y0 + kPanelH + 36, f.x_label.c_str());
    *s += buf;
    for (int t = 0; t <= 5; ++t) {  // y ticks: 5 intervals
      const double v = top * t / 5.0;
      std::snprintf(buf, sizeof buf,
                    "<line x1=\"%d\" y1=\"%.1f\" x2=\"%d\" y2=\"%.1f\" stroke=\"#ddd\"/>"
                    "<text x=\"%d\" y=\"%.1f\" text-anchor=\"end\">%.2f</text>\n",
                    x0, Y(v), x0 + kPanelW, Y(v), x0 - 5, Y(v) + 4, v);
      *s += buf;
    }
    for (double t : ticks) {
      std::snprintf(buf, sizeof buf,
                    "<line x1=\"%.1f\" y1=\"%d\" x2=\"%.1f\" y2=\"%d\" stroke=\"black\"/>"
                    "<text x=\"%.1f\" y=\"%d\" text-anchor=\"middle\">%g</text>\n",
                    X(t), y0 + kPanelH, X(t), y0 + kPanelH + 5, X(t), y0 + kPanelH + 18, t);
      *s += buf;
    }
    for (const Series& se : f.series) {
      *s += std::string("<polyline fill=\"none\" stroke-width=\"1.8\" stroke=\"") + kColors[se.color % 8] + "\"" +
            DashAttr(se.dash) + " points=\"";
      for (std::size_t i = 0; i < se.x.size() && p < se.y.size() && i < se.y[p].size(); ++i) {
        std::snprintf(buf, sizeof buf, "%.1f,%.1f ", X(se.x[i]), Y(std::min(se.y[p][i], top)));
        *s += buf;
      }
      *s += "\"/>\n";
    }
  }
}

}  // namespace

std::string ToSvg(const Figure& f) {
  double x_min = 1e300, x_max = -1e300;
  for (const Series& se : f.series)
    for (double x : se.x) x_min = std::min(x_min, x), x_max = std::max(x_max, x);
  if (x_min > x_max) x_min = 0, x_max = 1;
  if (x_max <= x_min) x_max = x_min + 1;
  const int n = static_cast<int>(f.panels.size());
  const int width = kLeft + n * kPanelW + std::max(0, n - 1) * kGap + 30 + kLegendW;
  const int height = kTop + kPanelH + 70;
  std::string s;
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"%d\" height=\"%d\" "
                "viewBox=\"0 0 %d %d\" font-family=\"sans-serif\" font-size=\"12\">\n"
                "<rect width=\"100%%\" height=\"100%%\" fill=\"white\"/>\n"
                "<text x=\"%d\" y=\"22\" font-size=\"15\">",
                width, height, width, height, kLeft);
  s += buf;
  s += f.title + "</text>\n";
  Panels(f, x_min, x_max, &s);
  const int lx = kLeft + n * kPanelW + std::max(0, n - 1) * kGap + 20;
  int ly = kTop + 6;
  for (const Series& se : f.series) {
    std::snprintf(buf, sizeof buf,
                  "<line x1=\"%d\" y1=\"%d\" x2=\"%d\" y2=\"%d\" stroke=\"%s\" stroke-width=\"2\"%s/>"
                  "<text x=\"%d\" y=\"%d\">",
                  lx, ly, lx + 28, ly, kColors[se.color % 8], DashAttr(se.dash).c_str(), lx + 34, ly + 4);
    s += buf;
    s += se.label + "</text>\n";
    ly += 16;
  }
  s += "</svg>\n";
  return s;
}

}  // namespace afford::evaluation::plot
