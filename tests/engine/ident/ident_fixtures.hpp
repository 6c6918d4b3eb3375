#pragma once
// Fixtures of the car identification tests: the public car, rules and Sakhir line, and a model
// lap turned into what the public timing feed gives (samples in time at about 4 Hz, speed rounded
// to 1 km/h, a distance that drifts from the line's arc length by a scale, the lap starting at
// another point of the loop).
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "api/car_io.hpp"
#include "api/track_io.hpp"
#include "engine/ident/car_fit.hpp"
#include "engine/model/car.hpp"
#include "engine/model/regulations.hpp"
#include "engine/model/track.hpp"

namespace pitwall::ident_fixtures {

using engine::Car;
using engine::Regulations;
using engine::Track;
using engine::ident::MeasuredLap;

inline std::string sakhir_path() {
  return std::string(PITWALL_SHARED_DIR) + "/tracks/racelines/Sakhir.csv";
}
inline Track sakhir(double step_m) {
  return api::resolve_track(sakhir_path(), step_m, "track");
}
inline Car public_car() {
  return api::resolve_car(std::string(PITWALL_SOURCE_DIR) + "/data/cars/f1-2021-public.json",
                          "car");
}
inline Regulations rules_2014_2021() {
  return api::resolve_regulations(
      std::string(PITWALL_SOURCE_DIR) + "/data/regulations/f1-2014-2021.json", "rules");
}

// A lap as a periodic profile along the line: times t_s[i] at s_m[i] (t_s[0] = 0, ascending),
// speeds v_mps[i], closing at length_m after lap_time_s.
struct LapProfile {
  double length_m = 0.0;
  double lap_time_s = 0.0;
  std::vector<double> s_m;
  std::vector<double> t_s;
  std::vector<double> v_mps;
};

// How the timing feed degrades a lap.
struct FeedDegradation {
  double start_on_line_m = 0.0;  // where on the line the measured lap starts (its distance 0)
  double distance_scale = 1.0;   // measured distance = distance_scale * arc length
  double sample_period_s = 0.25;
  double time_jitter_s = 0.0;  // uniform +- on each sample time
  bool round_to_kmh = true;
  unsigned seed = 1;
};

namespace detail {

// The profile's (s, t, v) at lap time tau in [0, lap_time_s) of a lap starting at s = 0, linear
// between nodes (the closing interval from the last node back to length_m / lap_time_s).
inline void at_time(const LapProfile& p, double tau, double& s, double& v) {
  const std::size_t n = p.s_m.size();
  const auto it = std::upper_bound(p.t_s.begin(), p.t_s.end(), tau);
  const std::size_t hi = static_cast<std::size_t>(it - p.t_s.begin());
  const std::size_t i0 = hi == 0 ? 0 : hi - 1;
  const double t0 = p.t_s[i0], s0 = p.s_m[i0], v0 = p.v_mps[i0];
  const double t1 = hi < n ? p.t_s[hi] : p.lap_time_s;
  const double s1 = hi < n ? p.s_m[hi] : p.length_m;
  const double v1 = hi < n ? p.v_mps[hi] : p.v_mps[0];
  const double w = t1 > t0 ? (tau - t0) / (t1 - t0) : 0.0;
  s = s0 + w * (s1 - s0);
  v = v0 + w * (v1 - v0);
}

// The profile's time at s in [0, length_m).
inline double time_at(const LapProfile& p, double s) {
  const std::size_t n = p.s_m.size();
  const auto it = std::upper_bound(p.s_m.begin(), p.s_m.end(), s);
  const std::size_t hi = static_cast<std::size_t>(it - p.s_m.begin());
  const std::size_t i0 = hi == 0 ? 0 : hi - 1;
  const double s1 = hi < n ? p.s_m[hi] : p.length_m;
  const double t1 = hi < n ? p.t_s[hi] : p.lap_time_s;
  const double w = s1 > p.s_m[i0] ? (s - p.s_m[i0]) / (s1 - p.s_m[i0]) : 0.0;
  return p.t_s[i0] + w * (t1 - p.t_s[i0]);
}

}  // namespace detail

// The lap as the feed records it, starting at `start_on_line_m`: the lap is periodic, so the car
// crossing that point drives the rest of the loop and then its beginning. Samples at
// k * period + jitter in [0, lap time); measured distance from the start point, scaled.
inline MeasuredLap feed_lap(const LapProfile& p, const FeedDegradation& d,
                            const std::string& name = "synthetic") {
  std::mt19937 rng(d.seed);
  std::uniform_real_distribution<double> jitter(-d.time_jitter_s, d.time_jitter_s);
  const double t_start = detail::time_at(p, d.start_on_line_m);
  MeasuredLap lap;
  lap.name = name;
  lap.lap_time_s = p.lap_time_s;
  lap.measured_length_m = d.distance_scale * p.length_m;
  const double margin = 1e-3;
  for (int k = 0;; ++k) {
    double tau = k * d.sample_period_s + (k == 0 ? 0.0 : jitter(rng));
    if (tau >= p.lap_time_s - margin) break;
    double abs_t = t_start + tau;
    double laps = 0.0;
    if (abs_t >= p.lap_time_s) {
      abs_t -= p.lap_time_s;
      laps = 1.0;
    }
    double s = 0.0, v = 0.0;
    detail::at_time(p, abs_t, s, v);
    const double from_start = s + laps * p.length_m - d.start_on_line_m;
    lap.time_s.push_back(tau);
    lap.distance_m.push_back(d.distance_scale * from_start);
    lap.speed_mps.push_back(d.round_to_kmh ? std::round(v * 3.6) / 3.6 : v);
  }
  return lap;
}

// The wrapped difference a - b in (-L/2, L/2].
inline double wrapped_difference(double a, double b, double length_m) {
  double d = std::fmod(a - b, length_m);
  if (d > 0.5 * length_m) d -= length_m;
  if (d <= -0.5 * length_m) d += length_m;
  return d;
}

}  // namespace pitwall::ident_fixtures
