// SVG line charts with round-number axes (chart.hpp).
#include "chart.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

namespace armplan::detail {
namespace {

/// Coordinates with 2 decimals: enough at screen resolution.
std::string px(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

bool usable(double x, double y, const ChartOptions& o) {
  return std::isfinite(x) && std::isfinite(y) && (!o.log_x || x > 0) && (!o.log_y || y > 0);
}

/// Data range of one axis, widened when empty or flat.
void finishRange(double& lo, double& hi, bool log) {
  if (!(lo <= hi)) {
    lo = log ? 1.0 : 0.0;
    hi = log ? 10.0 : 1.0;
  }
  if (log) {
    if (hi / lo < 1.0 + 1e-9) lo /= 2, hi *= 2;
  } else if (hi - lo <= 1e-12 * std::max(1.0, std::abs(hi))) {
    const double d = std::max(1.0, std::abs(hi)) * 0.5;
    lo -= d;
    hi += d;
  }
}

}  // namespace

std::vector<double> roundTicks(double lo, double hi, int target) {
  if (!(std::isfinite(lo) && std::isfinite(hi) && lo < hi)) return {lo, hi};
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10.0 * mag;
  for (double m : {1.0, 2.0, 5.0})
    if (m * mag >= raw * (1.0 - 1e-9)) {
      step = m * mag;
      break;
    }
  const double first = std::floor(lo / step + 1e-9), last = std::ceil(hi / step - 1e-9);
  std::vector<double> ticks;
  for (double k = first; k <= last + 0.5; k += 1.0)
    ticks.push_back(k * step == 0.0 ? 0.0 : k * step);
  return ticks;
}

std::vector<double> logTicks(double lo, double hi) {
  const int d0 = static_cast<int>(std::floor(std::log10(lo) + 1e-9));
  const int d1 = static_cast<int>(std::ceil(std::log10(hi) - 1e-9));
  const bool fine = d1 - d0 < 3;
  std::vector<double> ticks;
  for (int d = d0; d <= d1; ++d) {
    const double p = std::pow(10.0, d);
    ticks.push_back(p);
    if (fine && d < d1) {
      ticks.push_back(2 * p);
      ticks.push_back(5 * p);
    }
  }
  return ticks;
}

std::string tickLabel(double value, double step) {
  if (value == 0.0) return "0";
  const double a = std::abs(value);
  char buf[40];
  if (a >= 1e6 || a < 1e-4) {
    std::snprintf(buf, sizeof buf, "%.3g", value);
    return buf;
  }
  const int decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
  std::snprintf(buf, sizeof buf, "%.*f", std::min(decimals, 10), value);
  return buf;
}

std::string xmlEscape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string lineChartSvg(const ChartOptions& o, const std::vector<ChartSeries>& series) {
  const int W = o.width, H = o.height, ml = 80, mt = 40, mr = 170, mb = 50;
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const ChartSeries& s : series)
    for (size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
      if (!usable(s.x[i], s.y[i], o)) continue;
      x0 = std::min(x0, s.x[i]);
      x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]);
      y1 = std::max(y1, s.y[i]);
    }
  if (o.y_from_zero && !o.log_y && y0 <= y1) y0 = std::min(y0, 0.0), y1 = std::max(y1, 0.0);
  finishRange(x0, x1, o.log_x);
  finishRange(y0, y1, o.log_y);
  std::vector<double> xt = o.log_x ? logTicks(x0, x1) : roundTicks(x0, x1);
  const std::vector<double> yt = o.log_y ? logTicks(y0, y1) : roundTicks(y0, y1);
  // The axes run from the first tick to the last (x: the data's range when tight).
  auto axis = [](double v, bool log) { return log ? std::log10(v) : v; };
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1.0;
  if (o.x_tight) {
    std::erase_if(xt, [&](double v) {
      return v < x0 - 1e-9 * std::abs(xstep) || v > x1 + 1e-9 * std::abs(xstep);
    });
    if (xt.empty()) xt = {x0};
  }
  const double ax0 = axis(o.x_tight ? x0 : xt.front(), o.log_x);
  const double ax1 = axis(o.x_tight ? x1 : xt.back(), o.log_x);
  const double ay0 = axis(yt.front(), o.log_y), ay1 = axis(yt.back(), o.log_y);
  auto X = [&](double v) { return ml + (axis(v, o.log_x) - ax0) / (ax1 - ax0) * W; };
  auto Y = [&](double v) { return mt + H - (axis(v, o.log_y) - ay0) / (ay1 - ay0) * H; };
  auto label = [](const std::vector<double>& t, size_t k, bool log, double step) {
    if (log) {
      // Plain numbers from 0.001 to 1000, else m·10^e with a superscript exponent.
      char buf[64];
      if (t[k] >= 1e-3 && t[k] < 1e4) {
        std::snprintf(buf, sizeof buf, "%g", t[k]);
        return std::string(buf);
      }
      const int e = static_cast<int>(std::floor(std::log10(t[k]) + 1e-9));
      const double m = t[k] / std::pow(10.0, e);
      const std::string lead = std::abs(m - 1.0) < 1e-9 ? "" : tickLabel(std::round(m), 1.0) + "·";
      std::snprintf(buf, sizeof buf, "%s10<tspan dy=\"-5\" font-size=\"9\">%d</tspan>",
                    lead.c_str(), e);
      return std::string(buf);
    }
    return tickLabel(t[k], step);
  };
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << ml + W + mr << "\" height=\""
    << mt + H + mb << "\" viewBox=\"0 0 " << ml + W + mr << " " << mt + H + mb
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << ml << "\" y=\"24\" font-size=\"15\">" << xmlEscape(o.title) << "</text>\n";
  for (size_t k = 0; k < xt.size(); ++k) {
    const std::string p = px(X(xt[k]));
    s << "<line x1=\"" << p << "\" y1=\"" << mt << "\" x2=\"" << p << "\" y2=\"" << mt + H
      << "\" stroke=\"#eee\"/><text x=\"" << p << "\" y=\"" << mt + H + 16
      << "\" text-anchor=\"middle\" class=\"xtick\">" << label(xt, k, o.log_x, xstep)
      << "</text>\n";
  }
  for (size_t k = 0; k < yt.size(); ++k) {
    const std::string p = px(Y(yt[k]));
    s << "<line x1=\"" << ml << "\" y1=\"" << p << "\" x2=\"" << ml + W << "\" y2=\"" << p
      << "\" stroke=\"#eee\"/><text x=\"" << ml - 6 << "\" y=\"" << px(Y(yt[k]) + 4)
      << "\" text-anchor=\"end\" class=\"ytick\">"
      << label(yt, k, o.log_y, yt.size() > 1 ? yt[1] - yt[0] : 1.0) << "</text>\n";
  }
  s << "<rect x=\"" << ml << "\" y=\"" << mt << "\" width=\"" << W << "\" height=\"" << H
    << "\" fill=\"none\" stroke=\"#333\"/>\n"
    << "<text x=\"" << ml + W / 2 << "\" y=\"" << mt + H + 38 << "\" text-anchor=\"middle\">"
    << xmlEscape(o.x_label) << "</text>\n"
    << "<text transform=\"translate(18," << mt + H / 2 << ") rotate(-90)\" text-anchor=\"middle\">"
    << xmlEscape(o.y_label) << "</text>\n";
  int legend = 0;
  for (const ChartSeries& c : series) {
    const size_t n = std::min(c.x.size(), c.y.size());
    const size_t stride = std::max<size_t>(1, n / static_cast<size_t>(std::max(1, o.max_points)));
    std::ostringstream pts;
    int count = 0;
    for (size_t i = 0; i < n; ++i) {
      if (i % stride != 0 && i + 1 != n) continue;
      if (!usable(c.x[i], c.y[i], o)) continue;
      pts << (count++ ? " " : "") << px(X(c.x[i])) << "," << px(Y(c.y[i]));
      if (c.markers)
        s << "<circle cx=\"" << px(X(c.x[i])) << "\" cy=\"" << px(Y(c.y[i])) << "\" r=\"3\" fill=\""
          << c.colour << "\"/>\n";
    }
    const char* dash = c.dashed ? " stroke-dasharray=\"5,4\"" : "";
    s << "<polyline fill=\"none\" stroke=\"" << c.colour << "\" stroke-width=\"1.8\"" << dash
      << " points=\"" << pts.str() << "\"/>\n";
    const int ly = mt + 10 + 18 * legend;
    s << "<line x1=\"" << ml + W + 12 << "\" y1=\"" << ly << "\" x2=\"" << ml + W + 34 << "\" y2=\""
      << ly << "\" stroke=\"" << c.colour << "\" stroke-width=\"2\"" << dash << "/><text x=\""
      << ml + W + 40 << "\" y=\"" << ly + 4 << "\">" << xmlEscape(c.name) << "</text>\n";
    ++legend;
  }
  s << "</svg>\n";
  return s.str();
}

}  // namespace armplan::detail
