#pragma once
// Fitting the whole lap-time map of §V from solved laps: validation of the points, the 75/25
// split, the nominal fit (58), the battery correction (59)-(62) on the residuals of the
// battery-limit points, and the validation metrics.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/map/battery_fit.hpp"
#include "engine/map/lap_time_map.hpp"
#include "engine/map/map_fit_options.hpp"
#include "engine/map/map_point.hpp"
#include "engine/map/nominal_fit.hpp"
#include "engine/map/ripple.hpp"

namespace pitwall::engine {

struct MapFitReport {
  NominalFitReport nominal;
  BatteryFitReport battery;
  std::optional<RippleReport> ripple;  // with a ripple check
  int nominal_attempts = 1;            // nominal fits made (ripple check: more than one)
  std::vector<std::string> warnings;   // both of the above, plus the fit's own
};

struct MapFit {
  LapTimeMap map;
  MapFitReport report;
};

// Points with ok == false are excluded (counted in map.counts.excluded). Throws InputError
// naming "points[i].<field>" for a non-finite or unphysical value of an ok point, and when
// there are too few nominal points or the options are out of range.
MapFit fit_lap_time_map(const std::vector<MapPoint>& points, const MapFitOptions& options);

// The same, checked for ripples (§V: on lines through the flat region the map may have no local
// minimum the data does not have). A nominal fit that fails the check is redone with other
// network initialisations (the split stays), up to `attempts` in all; the first that passes is
// kept, else the one with the fewest and shallowest false minima (and a warning). The ripple
// report of the kept fit is in report.ripple.
MapFit fit_lap_time_map(const std::vector<MapPoint>& points, const MapFitOptions& options,
                        const RippleCheckOptions& ripple, int attempts);

// The split the fit uses: the ok nominal points and the ok battery-limit points are each split
// validation_fraction / rest by a permutation from the seed, in the order given. Not-ok points
// are flagged false. Recomputing metrics from stored points needs the same order.
std::vector<bool> map_validation_split(const std::vector<MapPoint>& points,
                                       double validation_fraction, std::uint64_t seed);

// The metrics of MapMetrics on the ok points flagged in `is_validation` (the nominal training
// RMSE on the others). Battery points count as affected above map.metrics.affected_threshold_s.
MapMetrics map_metrics(const LapTimeMap& map, const std::vector<MapPoint>& points,
                       const std::vector<bool>& is_validation);

}  // namespace pitwall::engine
