#pragma once
// Step 1 of the car fit, the paper's identification (§IV-C, after [20]): Newton's second law
// turns the measured speed trace into force points, and each half-axis (48)-(50) is fitted as
// the upper envelope of its points.
//
// Force points: F_p = m a + F_d(v, gamma, theta) (15)-(19) from the smoothed acceleration and the
// start car's drag; F_lat = m v^2 gamma (42) from the line's curvature at the sample's place.
// Envelope: the points are grouped in speed bands; a band's capacity is its k-th largest force
// (k = envelope_rank), so that k - 1 outliers in a band (a curvature spike of the line, a kerb)
// cannot lift the envelope, while a car at the limit in every corner still marks it. Traction
// points where the power unit, not the grip, limits (F_p v above 80 % of the wheel power of the
// full power unit) are left out: they say nothing about the tyres. The coefficients follow from
// a least-squares fit of (48)-(50) to the band capacities, with a weak pull (a tenth of one
// band's weight) towards the start car where a band range cannot tell the terms apart.
#include <string>
#include <vector>

#include "engine/ident/car_fit.hpp"

namespace pitwall::engine::ident {

ForcePoints force_points(const std::vector<double>& speed_mps,
                         const std::vector<double>& acceleration_mps2,
                         const std::vector<double>& s_on_line, const Track& track, const Car& car,
                         double mass_kg);

struct EnvelopeBand {
  double v_mps = 0.0;    // speed of the band's envelope point
  double force_n = 0.0;  // its force
  double mass_kg = 0.0;  // of the lap it came from
};

struct EnvelopeAxisFit {
  std::string axis;  // "lateral", "traction", "braking"
  std::vector<EnvelopeBand> bands;
  bool fitted = false;  // false: too few bands, the start car's axis kept
  double rms_n = 0.0;   // of the fit at the bands
};

struct EnvelopeFit {
  Car car;
  std::vector<EnvelopeAxisFit> axes;
  std::vector<std::string> warnings;
};

// `masses_kg[i]`: the mass of lap i. Only the coefficients listed in `free` change.
EnvelopeFit fit_envelope(const std::vector<ForcePoints>& points,
                         const std::vector<double>& masses_kg, const Car& start,
                         const Regulations& rules, const std::vector<FitParameter>& free,
                         double speed_band_mps, int envelope_rank);

}  // namespace pitwall::engine::ident
