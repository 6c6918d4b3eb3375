#pragma once
// Golden-section search for the minimum of a unimodal function on [a, b], down to a bracket of
// `tolerance`: the fuel-load sweep's refinement (engine/race/fuel_sweep.cpp) and the alignment
// of a measured lap by its best shift (engine/ident/lap_comparison.cpp). Each step costs one
// evaluation; returns the bracket's midpoint.
#include <cmath>

namespace pitwall::engine {

template <typename F>
double golden_section_minimum(F&& f, double a, double b, double tolerance) {
  const double r = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - r * (b - a), d = a + r * (b - a);
  double fc = f(c), fd = f(d);
  while (b - a > tolerance) {
    if (fc < fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - r * (b - a);
      fc = f(c);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + r * (b - a);
      fd = f(d);
    }
  }
  return 0.5 * (a + b);
}

}  // namespace pitwall::engine
