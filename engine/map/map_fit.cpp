#include "engine/map/map_fit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <tuple>

#include "engine/map/rng.hpp"
#include "engine/model/error.hpp"

namespace pitwall::engine {

namespace {

void validate_points(const std::vector<MapPoint>& points) {
  std::vector<FieldProblem> problems;
  for (std::size_t i = 0; i < points.size() && problems.size() < 20; ++i) {
    const MapPoint& p = points[i];
    if (!p.ok) continue;
    const std::string at = "points[" + std::to_string(i) + "].";
    const double values[5] = {p.fuel_j, p.battery_delta_j, p.mass_kg, p.battery_init_j,
                              p.lap_time_s};
    const char* names[5] = {"fuel_j", "battery_delta_j", "mass_kg", "battery_init_j", "lap_time_s"};
    for (int k = 0; k < 5; ++k)
      if (!std::isfinite(values[k]) && (k != 3 || !p.nominal))
        problems.push_back({at + names[k], "must be finite", ""});
    if (!(p.mass_kg > 0.0)) problems.push_back({at + "mass_kg", "must be positive", "> 0"});
    if (!(p.lap_time_s > 0.0)) problems.push_back({at + "lap_time_s", "must be positive", "> 0"});
  }
  if (!problems.empty()) throw InputError(problems);
}

void validate_options(const MapFitOptions& o) {
  if (!(o.validation_fraction > 0.0 && o.validation_fraction <= 0.5))
    throw InputError("validation_fraction", "must be in (0, 0.5]", "(0, 0.5]");
  const LmOptions* lms[2] = {&o.nominal.lm, &o.battery.zeta_lm};
  for (const LmOptions* lm : lms)
    if (lm->restarts < 1 || lm->patience < 1 || lm->max_epochs < 1)
      throw InputError("lm", "restarts, patience and max_epochs must be >= 1", ">= 1");
  if (o.battery.network_hidden < 1)
    throw InputError("battery.network_hidden", "must be at least 1", ">= 1");
  const double cap = o.nominal.branches.far_rising_cap_s;
  if (!(cap >= 0.0 && std::isfinite(cap)))
    throw InputError("nominal.branches.far_rising_cap_s", "must be finite and >= 0 (0 = no cap)",
                     ">= 0");
  const double gw = o.nominal.gradient.weight;
  if (!(gw >= 0.0 && std::isfinite(gw)))
    throw InputError("nominal.gradient.weight", "must be finite and >= 0 (0 = lap times only)",
                     ">= 0");
}

InputRange range_of(const std::vector<MapPoint>& pts, double MapPoint::*field) {
  InputRange r{INFINITY, -INFINITY};
  for (const MapPoint& p : pts) {
    r.min = std::min(r.min, p.*field);
    r.max = std::max(r.max, p.*field);
  }
  if (pts.empty()) r = InputRange{0.0, 0.0};
  return r;
}

double rms(double sum_sq, std::size_t n) {
  return n > 0 ? std::sqrt(sum_sq / static_cast<double>(n)) : 0.0;
}

// The floor of each far rising point (BranchOptions::far_rising_cap_s), NaN elsewhere: the
// assignment the nominal fit makes, on the ok nominal points, mapped back to `points`.
std::vector<double> far_floors(const std::vector<MapPoint>& points, const BranchOptions& o) {
  std::vector<MapPoint> nominal;
  std::vector<std::size_t> at;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (points[i].ok && points[i].nominal) {
      nominal.push_back(points[i]);
      at.push_back(i);
    }
  std::vector<double> floors(points.size(), NAN);
  if (nominal.empty()) return floors;
  const BranchAssignment a = assign_branches(nominal, o);
  for (std::size_t k = 0; k < at.size(); ++k) floors[at[k]] = a.far_floor_s[k];
  return floors;
}

// What the battery bounds cost at each battery-limit point. A battery line (one ΔE_f, ΔE_b, m,
// varying E_b,init) has a plateau where no bound binds: at least two of its points within
// kPlateauS of its fastest one. There the effect is measured against the plateau - exact, both
// are solves of the same problem, and on a map build's lines the plateau is the line's nominal
// lap itself (api/worker_protocol.cpp) - instead of against T_nom, whose fitting error at that
// (ΔE_f, ΔE_b, m) would otherwise count as effect and has to be absorbed by a threshold of
// several training RMSEs (which then hides real but small effects). Lines without a plateau
// (scattered or noisy data) keep r = T - T_nom.
constexpr double kPlateauS = 1e-3;

struct BatteryEffect {
  std::vector<double> residual_s;  // per point
  std::vector<bool> on_plateau;    // per point: residual measured against its line's plateau
};

BatteryEffect battery_effect(const LapTimeMap& map, const std::vector<MapPoint>& points) {
  using Line = std::tuple<double, double, double>;
  auto line_of = [](const MapPoint& p) { return Line{p.fuel_j, p.battery_delta_j, p.mass_kg}; };
  std::map<Line, double> fastest;
  for (const MapPoint& p : points) {
    auto [it, added] = fastest.try_emplace(line_of(p), p.lap_time_s);
    if (!added) it->second = std::min(it->second, p.lap_time_s);
  }
  std::map<Line, int> on_plateau;
  for (const MapPoint& p : points)
    if (p.lap_time_s <= fastest[line_of(p)] + kPlateauS) ++on_plateau[line_of(p)];
  BatteryEffect out;
  for (const MapPoint& p : points) {
    const Line line = line_of(p);
    const bool plateau = on_plateau[line] >= 2;
    out.on_plateau.push_back(plateau);
    out.residual_s.push_back(
        p.lap_time_s - (plateau ? fastest[line]
                                : nominal_lap_time_s(map, p.fuel_j, p.battery_delta_j, p.mass_kg)));
  }
  return out;
}

}  // namespace

std::vector<bool> map_validation_split(const std::vector<MapPoint>& points,
                                       double validation_fraction, std::uint64_t seed) {
  std::vector<bool> flags(points.size(), false);
  for (int set = 0; set < 2; ++set) {
    std::vector<std::size_t> idx;
    for (std::size_t i = 0; i < points.size(); ++i)
      if (points[i].ok && points[i].nominal == (set == 0)) idx.push_back(i);
    const std::vector<bool> v = validation_split(
        idx.size(), validation_fraction, derive_seed(seed, 100 + static_cast<std::uint64_t>(set)));
    for (std::size_t k = 0; k < idx.size(); ++k) flags[idx[k]] = v[k];
  }
  return flags;
}

MapMetrics map_metrics(const LapTimeMap& map, const std::vector<MapPoint>& points,
                       const std::vector<bool>& is_validation) {
  MapMetrics m = map.metrics;
  double sq_nom = 0.0, sq_bat = 0.0, sq_train = 0.0, sum_t = 0.0;
  std::size_t n_nom = 0, n_bat = 0, n_train = 0, n_affected = 0, n_conservative = 0;
  m.max_abs_nominal_s = m.max_abs_battery_s = 0.0;
  m.far_rising_min_margin_s = 0.0;
  const double thr = map.metrics.affected_threshold_s;
  const std::vector<double> floors = far_floors(points, map.fit_options.nominal.branches);
  bool any_far = false;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const MapPoint& p = points[i];
    if (!p.ok) continue;
    const double t_nom = nominal_lap_time_s(map, p.fuel_j, p.battery_delta_j, p.mass_kg);
    if (!std::isnan(floors[i])) {  // far rising point: not fitted, only held above its floor
      const double margin = t_nom - floors[i];
      m.far_rising_min_margin_s = any_far ? std::min(m.far_rising_min_margin_s, margin) : margin;
      any_far = true;
      continue;
    }
    if (!is_validation[i]) {
      if (p.nominal) {
        sq_train += (t_nom - p.lap_time_s) * (t_nom - p.lap_time_s);
        ++n_train;
      }
      continue;
    }
    sum_t += p.lap_time_s;
    if (p.nominal) {
      const double e = t_nom - p.lap_time_s;
      sq_nom += e * e;
      ++n_nom;
      m.max_abs_nominal_s = std::max(m.max_abs_nominal_s, std::abs(e));
    } else {
      const double t =
          map_lap_time_s(map, {p.fuel_j, p.battery_delta_j, p.mass_kg, p.battery_init_j});
      const double e = t - p.lap_time_s;
      sq_bat += e * e;
      ++n_bat;
      m.max_abs_battery_s = std::max(m.max_abs_battery_s, std::abs(e));
      if (p.lap_time_s - t_nom > thr) {
        ++n_affected;
        if (e >= -thr) ++n_conservative;
      }
    }
  }
  m.rmse_nominal_s = rms(sq_nom, n_nom);
  m.rmse_battery_s = rms(sq_bat, n_bat);
  m.rmse_full_s = rms(sq_nom + sq_bat, n_nom + n_bat);
  m.max_abs_full_s = std::max(m.max_abs_nominal_s, m.max_abs_battery_s);
  m.train_rmse_nominal_s = rms(sq_train, n_train);
  m.mean_lap_time_s = n_nom + n_bat > 0 ? sum_t / static_cast<double>(n_nom + n_bat) : 0.0;
  m.battery_conservative_fraction =
      n_affected > 0 ? static_cast<double>(n_conservative) / static_cast<double>(n_affected) : 1.0;
  return m;
}

namespace {

// A ripple report ordered by how bad it is: fewer false minima, then shallower.
bool fewer_ripples(const RippleReport& a, const RippleReport& b) {
  if (a.unexplained != b.unexplained) return a.unexplained < b.unexplained;
  return a.max_unexplained_depth_s < b.max_unexplained_depth_s;
}

MapFit fit_map(const std::vector<MapPoint>& points, const MapFitOptions& options,
               const RippleCheckOptions* ripple, int attempts) {
  validate_options(options);
  validate_points(points);
  MapFit fit;
  LapTimeMap& map = fit.map;
  map.fit_options = options;
  const std::vector<bool> is_val =
      map_validation_split(points, options.validation_fraction, options.seed);

  std::vector<MapPoint> nominal, battery;
  std::vector<bool> nominal_val, battery_val;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const MapPoint& p = points[i];
    if (!p.ok) {
      ++map.counts.excluded;
      continue;
    }
    (p.nominal ? nominal : battery).push_back(p);
    (p.nominal ? nominal_val : battery_val).push_back(is_val[i]);
  }
  const std::size_t min_nominal = 20;
  if (nominal.size() < min_nominal)
    throw InputError(
        "points",
        "too few ok nominal points to fit the map (" + std::to_string(nominal.size()) + ")",
        ">= " + std::to_string(min_nominal));
  MapPointCounts& c = map.counts;
  c.nominal_total = nominal.size();
  c.nominal_validation =
      static_cast<std::size_t>(std::count(nominal_val.begin(), nominal_val.end(), true));
  c.nominal_train = c.nominal_total - c.nominal_validation;
  c.battery_total = battery.size();
  c.battery_validation =
      static_cast<std::size_t>(std::count(battery_val.begin(), battery_val.end(), true));
  c.battery_train = c.battery_total - c.battery_validation;

  // Nominal map (58); with a ripple check, other initialisations until one passes.
  NominalFit nom;
  for (int attempt = 0; attempt < attempts; ++attempt) {
    const std::uint64_t seed =
        attempt == 0 ? options.seed
                     : derive_seed(options.seed, 1000 + static_cast<std::uint64_t>(attempt));
    NominalFit candidate = fit_nominal(nominal, nominal_val, options.nominal, seed);
    fit.report.nominal_attempts = attempt + 1;
    if (ripple == nullptr) {
      nom = std::move(candidate);
      break;
    }
    LapTimeMap trial = map;
    trial.n1 = candidate.n1;
    trial.n2 = candidate.n2;
    RippleReport report = check_ripples(trial, points, *ripple);
    const bool better = !fit.report.ripple || fewer_ripples(report, *fit.report.ripple);
    if (better) {
      nom = std::move(candidate);
      fit.report.ripple = std::move(report);
    }
    if (fit.report.ripple->ok()) break;
  }
  if (ripple != nullptr && !fit.report.ripple->ok()) {
    char text[200];
    std::snprintf(text, sizeof text,
                  "ripple check: %zu false minima (deepest %.2g ms) remain after %d nominal fits",
                  fit.report.ripple->unexplained, 1e3 * fit.report.ripple->max_unexplained_depth_s,
                  attempts);
    nom.report.warnings.push_back(text);
  }
  map.n1 = std::move(nom.n1);
  map.n2 = std::move(nom.n2);
  for (Branch b : nom.report.assignment.branch) {
    c.nominal_falling += on_falling(b) ? 1 : 0;
    c.nominal_rising += on_rising(b) ? 1 : 0;
  }
  c.nominal_lines = nom.report.assignment.lines;
  c.nominal_far_rising = nom.report.assignment.far;
  fit.report.nominal = std::move(nom.report);

  map.ranges.fuel_j = range_of(nominal, &MapPoint::fuel_j);
  map.ranges.battery_delta_j = range_of(nominal, &MapPoint::battery_delta_j);
  map.ranges.mass_kg = range_of(nominal, &MapPoint::mass_kg);
  map.ranges.battery_init_j = range_of(battery, &MapPoint::battery_init_j);

  // Training RMSE of T_nom where the battery-limit points are: the threshold above which a
  // battery point is affected where its effect is measured against T_nom (battery_effect).
  // Near them, not over the whole map: the rising branch's far end fits worse by a factor of
  // 3-6 (docs/maps.md) and would raise the threshold above the bounds' effect. "Near" is the
  // battery points' ΔE_f range widened to the next nominal ΔE_f on each side; far rising points
  // are not fitted and do not count.
  double f_lo = INFINITY, f_hi = -INFINITY;
  for (const MapPoint& p : battery) {
    f_lo = std::min(f_lo, p.fuel_j);
    f_hi = std::max(f_hi, p.fuel_j);
  }
  double below = -INFINITY, above = INFINITY;  // the next nominal ΔE_f outside [f_lo, f_hi]
  for (const MapPoint& p : nominal) {
    if (p.fuel_j < f_lo) below = std::max(below, p.fuel_j);
    if (p.fuel_j > f_hi) above = std::min(above, p.fuel_j);
  }
  const std::vector<double>& floors =
      fit.report.nominal.assignment.far_floor_s;  // per nominal point
  double sq = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < nominal.size(); ++i) {
    const MapPoint& p = nominal[i];
    if (nominal_val[i] || !std::isnan(floors[i])) continue;
    if (options.battery.affected_rmse_local && !battery.empty() &&
        (p.fuel_j < below || p.fuel_j > above))
      continue;
    const double e = nominal_lap_time_s(map, p.fuel_j, p.battery_delta_j, p.mass_kg) - p.lap_time_s;
    sq += e * e;
    ++n;
  }
  const double train_rmse = rms(sq, n);

  // Battery correction (59)-(62) on the bounds' effect at each training point.
  std::vector<MapPoint> battery_train;
  for (std::size_t i = 0; i < battery.size(); ++i)
    if (!battery_val[i]) battery_train.push_back(battery[i]);
  const double threshold =
      std::max(options.battery.affected_min_s, options.battery.affected_rmse_factor * train_rmse);
  map.metrics.affected_threshold_s = threshold;  // what map_metrics calls affected (vs T_nom)
  const BatteryEffect effect = battery_effect(map, battery_train);
  std::vector<double> thresholds;
  for (const bool plateau : effect.on_plateau)
    thresholds.push_back(plateau ? options.battery.affected_min_s : threshold);
  const auto fit_form = [&](BatteryZetaForm form) {
    BatteryFitOptions o = options.battery;
    o.zeta_form = form;
    return fit_battery_correction(battery_train, effect.residual_s, thresholds, o, options.seed);
  };
  BatteryFit bat;
  if (options.battery.zeta_form == BatteryZetaForm::kAuto) {
    // Both forms of ζ_x on the training points; the one that predicts the battery-limit
    // validation points better is kept (the paper's on a tie, e.g. without validation points).
    BatteryFit paper = fit_form(BatteryZetaForm::kPaper);
    BatteryFit network = fit_form(BatteryZetaForm::kNetwork);
    const auto validation_rmse = [&](const BatteryFit& b) {
      LapTimeMap trial = map;
      trial.lower = b.lower;
      trial.upper = b.upper;
      return map_metrics(trial, points, is_val).rmse_battery_s;
    };
    const double rmse_paper = validation_rmse(paper);
    const double rmse_network = validation_rmse(network);
    bat = rmse_network < rmse_paper ? std::move(network) : std::move(paper);
    bat.report.paper_validation_rmse_s = rmse_paper;
    bat.report.network_validation_rmse_s = rmse_network;
  } else {
    bat = fit_form(options.battery.zeta_form);
  }
  map.lower = std::move(bat.lower);
  map.upper = std::move(bat.upper);
  c.battery_affected_lower = bat.report.lower.affected;
  c.battery_affected_upper = bat.report.upper.affected;
  fit.report.battery = std::move(bat.report);

  map.metrics = map_metrics(map, points, is_val);
  fit.report.warnings = fit.report.nominal.warnings;
  fit.report.warnings.insert(fit.report.warnings.end(), fit.report.battery.warnings.begin(),
                             fit.report.battery.warnings.end());
  return fit;
}

}  // namespace

MapFit fit_lap_time_map(const std::vector<MapPoint>& points, const MapFitOptions& options) {
  return fit_map(points, options, nullptr, 1);
}

MapFit fit_lap_time_map(const std::vector<MapPoint>& points, const MapFitOptions& options,
                        const RippleCheckOptions& ripple, int attempts) {
  if (attempts < 1) throw InputError("attempts", "must be at least 1", ">= 1");
  return fit_map(points, options, &ripple, attempts);
}

}  // namespace pitwall::engine
