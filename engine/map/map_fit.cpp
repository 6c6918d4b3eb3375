#include "engine/map/map_fit.hpp"

#include <algorithm>
#include <cmath>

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
  const double thr = map.metrics.affected_threshold_s;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const MapPoint& p = points[i];
    if (!p.ok) continue;
    const double t_nom = nominal_lap_time_s(map, p.fuel_j, p.battery_delta_j, p.mass_kg);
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

MapFit fit_lap_time_map(const std::vector<MapPoint>& points, const MapFitOptions& options) {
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

  // Nominal map (58).
  NominalFit nom = fit_nominal(nominal, nominal_val, options.nominal, options.seed);
  map.n1 = std::move(nom.n1);
  map.n2 = std::move(nom.n2);
  for (Branch b : nom.report.assignment.branch) {
    c.nominal_falling += on_falling(b) ? 1 : 0;
    c.nominal_rising += on_rising(b) ? 1 : 0;
  }
  c.nominal_lines = nom.report.assignment.lines;
  fit.report.nominal = std::move(nom.report);

  map.ranges.fuel_j = range_of(nominal, &MapPoint::fuel_j);
  map.ranges.battery_delta_j = range_of(nominal, &MapPoint::battery_delta_j);
  map.ranges.mass_kg = range_of(nominal, &MapPoint::mass_kg);
  map.ranges.battery_init_j = range_of(battery, &MapPoint::battery_init_j);

  // Training RMSE of T_nom sets the threshold above which a battery point is affected.
  double sq = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < nominal.size(); ++i) {
    if (nominal_val[i]) continue;
    const MapPoint& p = nominal[i];
    const double e = nominal_lap_time_s(map, p.fuel_j, p.battery_delta_j, p.mass_kg) - p.lap_time_s;
    sq += e * e;
    ++n;
  }
  const double train_rmse = rms(sq, n);
  const double threshold =
      std::max(options.battery.affected_min_s, options.battery.affected_rmse_factor * train_rmse);
  map.metrics.affected_threshold_s = threshold;

  // Battery correction (59)-(62) on the training residuals.
  std::vector<MapPoint> battery_train;
  std::vector<double> residual;
  for (std::size_t i = 0; i < battery.size(); ++i) {
    if (battery_val[i]) continue;
    const MapPoint& p = battery[i];
    battery_train.push_back(p);
    residual.push_back(p.lap_time_s -
                       nominal_lap_time_s(map, p.fuel_j, p.battery_delta_j, p.mass_kg));
  }
  BatteryFit bat =
      fit_battery_correction(battery_train, residual, threshold, options.battery, options.seed);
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

}  // namespace pitwall::engine
