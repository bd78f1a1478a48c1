// The chart module of the run plots and the benchmark report: round-number ticks on random
// ranges, log ticks, tick labels, XML escaping, and what the run plots contain.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <regex>
#include <string>

#include "../src/util/chart.hpp"
#include "armplan/scenario/report.hpp"

using namespace armplan;
using namespace armplan::detail;

TEST(Chart, TicksAreRoundAndCoverRandomRanges) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int trial = 0; trial < 20000; ++trial) {
    const double scale = std::pow(10.0, 12 * u(rng) - 6);
    const double lo = trial % 7 == 0 ? 0.0 : (2 * u(rng) - 1) * scale;
    const double hi = lo + scale * std::pow(10.0, 3 * u(rng) - 2);
    const std::vector<double> t = roundTicks(lo, hi);
    ASSERT_GE(t.size(), 3u) << lo << " " << hi;
    ASSERT_LE(t.size(), 12u) << lo << " " << hi;
    const double step = t[1] - t[0];
    const double mag = std::pow(10.0, std::floor(std::log10(step) + 1e-9));
    const double m = step / mag;
    EXPECT_TRUE(std::abs(m - 1) < 1e-6 || std::abs(m - 2) < 1e-6 || std::abs(m - 5) < 1e-6)
        << "step " << step;
    for (size_t k = 0; k < t.size(); ++k) {
      EXPECT_NEAR(t[k] / step, std::round(t[k] / step), 1e-6) << k;
      if (k) {
        EXPECT_NEAR(t[k] - t[k - 1], step, 1e-9 * std::max(step, std::abs(t[k])));
      }
    }
    EXPECT_LE(t.front(), lo + 1e-9 * step);
    EXPECT_GE(t.back(), hi - 1e-9 * step);
    EXPECT_GT(t.front(), lo - step);
    EXPECT_LT(t.back(), hi + step);
  }
}

TEST(Chart, TickLabelsAreShort) {
  const std::vector<double> t = roundTicks(-4.383, 34.19);
  std::vector<std::string> labels;
  for (double v : t) labels.push_back(tickLabel(v, t[1] - t[0]));
  EXPECT_EQ(labels, (std::vector<std::string>{"-10", "0", "10", "20", "30", "40"}));
  const std::vector<double> f = roundTicks(0.0, 0.5);
  EXPECT_EQ(tickLabel(f[3], f[1] - f[0]), "0.3");
  EXPECT_EQ(tickLabel(0.0, 0.1), "0");
  EXPECT_EQ(logTicks(0.003, 40.0), (std::vector<double>{1e-3, 1e-2, 1e-1, 1.0, 10.0, 100.0}));
  EXPECT_EQ(logTicks(3.0, 40.0), (std::vector<double>{1, 2, 5, 10, 20, 50, 100}));
}

TEST(Chart, TextIsEscapedAndRunPlotsHaveRoundAxes) {
  EXPECT_EQ(xmlEscape("a & b <c> \"d\" 'e'"), "a &amp; b &lt;c&gt; &quot;d&quot; &apos;e&apos;");
  std::vector<double> t, y;
  for (int k = 0; k <= 1000; ++k) {
    t.push_back(0.0149 * k);
    y.push_back(-4.383 + 38.573 * std::sin(0.01 * k) * std::sin(0.01 * k));
    y.push_back(std::cos(0.003 * k));
  }
  const std::string svg = seriesSvg("R&D <cell>", "q [rad]", t, y, 2);
  EXPECT_NE(svg.find("R&amp;D &lt;cell&gt;"), std::string::npos);
  EXPECT_EQ(svg.find("R&D"), std::string::npos);
  // Each axis: labels at equal steps of 1, 2 or 5 × 10^k, each a whole number of steps.
  for (const char* axis : {"x", "y"}) {
    const std::regex tick(std::string("class=\"") + axis + "tick\">([^<]*)<");
    std::vector<double> v;
    for (auto it = std::sregex_iterator(svg.begin(), svg.end(), tick); it != std::sregex_iterator();
         ++it)
      v.push_back(std::stod((*it)[1].str()));
    ASSERT_GE(v.size(), 3u) << axis;
    const double step = v[1] - v[0];
    const double mag = std::pow(10.0, std::floor(std::log10(step) + 1e-9));
    EXPECT_NEAR(std::fmod(step / mag, 1.0), 0.0, 1e-9) << axis;
    EXPECT_TRUE(std::round(step / mag) == 1 || std::round(step / mag) == 2 ||
                std::round(step / mag) == 5)
        << axis << " step " << step;
    for (size_t k = 0; k < v.size(); ++k) {
      EXPECT_NEAR(v[k] / step, std::round(v[k] / step), 1e-9) << axis << " " << v[k];
    }
  }
  EXPECT_NE(svg.find(">joint 2<"), std::string::npos);
}
