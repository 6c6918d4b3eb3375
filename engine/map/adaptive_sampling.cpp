#include "engine/map/adaptive_sampling.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <future>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "engine/map/map_fit.hpp"
#include "engine/map/rng.hpp"
#include "engine/model/error.hpp"

namespace pitwall::engine {

namespace {

constexpr int kPrimes[8] = {2, 3, 5, 7, 11, 13, 17, 19};

// Streams of derive_seed(design.seed, .): each use of randomness has its own.
constexpr std::uint64_t kNominalDesignStream = 1;
constexpr std::uint64_t kBatteryDesignStream = 2;
constexpr std::uint64_t kCommitteeStream = 500;
constexpr std::uint64_t kNominalPoolStream = 1000;
constexpr std::uint64_t kBatteryPoolStream = 100000;

// Fuel values at which a candidate's line (its ΔE_b, m) is evaluated to find the fit's minimum
// along ΔE_f: 1 % of the default box's 42 MJ is well within the kink's flat bottom.
constexpr int kLineSamples = 81;

double radical_inverse(std::size_t n, int base) {
  double inv = 1.0 / base, f = inv, x = 0.0;
  while (n > 0) {
    x += f * static_cast<double>(n % static_cast<std::size_t>(base));
    n /= static_cast<std::size_t>(base);
    f *= inv;
  }
  return x;
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

double width(const InputRange& r) {
  return r.max - r.min > 0.0 ? r.max - r.min : 1.0;
}

bool admissible(const AdaptiveDesign& d, double battery_delta_j, double battery_init_j) {
  const double end_j = battery_init_j + battery_delta_j;
  return battery_init_j <= d.battery_window_j && end_j >= 0.0 && end_j <= d.battery_window_j;
}

DesignBox battery_box(const AdaptiveDesign& d) {
  return {{d.battery_set_delta_j.min, d.battery_init_j.min},
          {d.battery_set_delta_j.max, d.battery_init_j.max}};
}

// `count` admissible battery-limit inputs from a shifted Halton sequence over (ΔE_b, E_b,init),
// the k-th at the k-th of the (ΔE_f, m) combinations, cycled through.
std::vector<MapInput> battery_inputs(const AdaptiveDesign& d, std::size_t count,
                                     std::uint64_t seed) {
  std::vector<MapInput> out;
  const DesignBox box = battery_box(d);
  const std::size_t combos = d.battery_fuel_j.size() * d.battery_mass_kg.size();
  std::size_t offset = 0;
  // The window's admissible share of the box is at least a quarter for any sensible window; a
  // bounded loop all the same, in case a box lies wholly outside it.
  while (out.size() < count && offset < 64 * count + 64) {
    const std::size_t chunk = count;
    for (const auto& x : halton_design(box, chunk, offset, seed)) {
      if (out.size() >= count) break;
      if (!admissible(d, x[0], x[1])) continue;
      const std::size_t k = out.size() % combos;
      out.push_back({d.battery_fuel_j[k % d.battery_fuel_j.size()], x[0],
                     d.battery_mass_kg[k / d.battery_fuel_j.size()], x[1]});
    }
    offset += chunk;
  }
  return out;
}

// Inputs normalised to the design's boxes, for distances: (ΔE_f, ΔE_b, m) of nominal points,
// (ΔE_f, ΔE_b, m, E_b,init) of battery-limit points (ΔE_b and E_b,init over the battery box).
Eigen::Vector4d normalised(const AdaptiveDesign& d, bool nominal, const MapInput& in) {
  const InputRange& b = nominal ? d.battery_delta_j : d.battery_set_delta_j;
  return {(in.fuel_j - d.fuel_j.min) / width(d.fuel_j), (in.battery_delta_j - b.min) / width(b),
          (in.mass_kg - d.mass_kg.min) / width(d.mass_kg),
          nominal ? 0.0 : (in.battery_init_j - d.battery_init_j.min) / width(d.battery_init_j)};
}

struct Scored {
  MapInput input;
  double score = 0.0;
};

// Greedy by score: each pick at least `min_distance` (normalised) from every point of `taken`
// and every earlier pick; the distance is halved until `count` are picked or it is negligible.
// Ties in score keep the pool's order, so the choice is deterministic.
std::vector<MapInput> pick_spread(const AdaptiveDesign& d, bool nominal, std::vector<Scored> pool,
                                  const std::vector<MapInput>& taken, std::size_t count,
                                  double min_distance) {
  std::stable_sort(pool.begin(), pool.end(),
                   [](const Scored& a, const Scored& b) { return a.score > b.score; });
  std::vector<Eigen::Vector4d> near;
  for (const MapInput& t : taken) near.push_back(normalised(d, nominal, t));
  std::vector<MapInput> out;
  std::vector<bool> used(pool.size(), false);
  for (double dist = min_distance; out.size() < count && dist > 1e-4; dist *= 0.5) {
    const double d2 = dist * dist;
    for (std::size_t i = 0; i < pool.size() && out.size() < count; ++i) {
      if (used[i]) continue;
      const Eigen::Vector4d x = normalised(d, nominal, pool[i].input);
      bool far_enough = true;
      for (const Eigen::Vector4d& y : near)
        if ((x - y).squaredNorm() < d2) {
          far_enough = false;
          break;
        }
      if (!far_enough) continue;
      used[i] = true;
      near.push_back(x);
      out.push_back(pool[i].input);
    }
  }
  return out;
}

double mean(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

double stddev(const std::vector<double>& v) {
  const double m = mean(v);
  double sq = 0.0;
  for (double x : v) sq += (x - m) * (x - m);
  return v.empty() ? 0.0 : std::sqrt(sq / static_cast<double>(v.size()));
}

// The committee's predictions of T_nom at (ΔE_f, ΔE_b, m).
std::vector<double> nominal_predictions(const std::vector<MapFit>& committee, double f, double b,
                                        double m) {
  std::vector<double> out;
  for (const MapFit& fit : committee) out.push_back(nominal_lap_time_s(fit.map, f, b, m));
  return out;
}

// A round's line's ΔE_f offsets from where the committee's T_nom starts to rise along it, as
// fractions of the box's ΔE_f width, for `count` points: from 0.19 below to 0.06 above (10
// points), closest (under 1 % of the width) just below the rise: up the rising branch of Fig. 8
// T_nom climbs seconds within a megajoule from a flat bottom, and where that cliff starts, which
// moves with ΔE_b and m, is what a map built from lines gets wrong between them. The falling
// branch below is smooth, and its laps' sensitivities carry it.
std::vector<double> line_offsets(int count) {
  // 60 % of the points at and below the rise, closing in on it cubically; the rest above it at
  // 1.5 % of the width each, so that the line's last lap before the stop lands up the cliff.
  const int below = std::max(1, (3 * count + 4) / 5);
  std::vector<double> out;
  for (int k = 0; k < below; ++k) {
    const double u = below > 1 ? -1.0 + static_cast<double>(k) / (below - 1) : 0.0;
    out.push_back(0.19 * (0.1 * u + 0.9 * u * u * u));
  }
  for (int k = 1; k <= count - below; ++k) out.push_back(0.015 * k);
  return out;
}

// Within this much of the committee's minimum along a line, T_nom is the line's flat bottom.
constexpr double kFlatBottomS = 0.03;

int lines_of(int points, int line_points) {
  return std::max(1, points / std::max(1, line_points));
}

struct Line {
  double battery_delta_j = 0.0;
  double mass_kg = 0.0;
  std::vector<double> fuel_j;  // ascending
  double score = 0.0;
};

// A solved line's (ΔE_b, m), normalised to the box, and the highest ΔE_f of a lap solved on it.
struct SolvedLine {
  Eigen::Vector2d at;
  double top_fuel_j = 0.0;
};

Eigen::Vector2d line_position(const AdaptiveDesign& d, double battery_delta_j, double mass_kg) {
  return {(battery_delta_j - d.battery_delta_j.min) / width(d.battery_delta_j),
          (mass_kg - d.mass_kg.min) / width(d.mass_kg)};
}

// The nominal points' lines with at least one solved lap, in the order of their first point.
std::vector<SolvedLine> solved_lines(const AdaptiveDesign& d, const std::vector<MapPoint>& points) {
  std::vector<SolvedLine> out;
  std::map<std::pair<double, double>, std::size_t> at;
  for (const MapPoint& p : points) {
    if (!p.nominal || !p.is_lap()) continue;
    const auto [it, added] = at.try_emplace({p.battery_delta_j, p.mass_kg}, out.size());
    if (added) out.push_back({line_position(d, p.battery_delta_j, p.mass_kg), p.fuel_j});
    out[it->second].top_fuel_j = std::max(out[it->second].top_fuel_j, p.fuel_j);
  }
  return out;
}

// The highest ΔE_f of a solved lap on the (at most) three solved lines nearest (ΔE_b, m): where
// a new line's laps stop converging, about its kink. A fit extrapolates past it (up the
// rising branch only bounds and failures are stored), so its minimum along ΔE_f may lie far
// above it: a line placed there would be all cold, failing solves.
std::optional<double> nearby_top_fuel(const std::vector<SolvedLine>& lines,
                                      const Eigen::Vector2d& at) {
  std::vector<std::pair<double, double>> by_distance;  // (squared distance, top ΔE_f)
  for (const SolvedLine& l : lines)
    by_distance.push_back({(l.at - at).squaredNorm(), l.top_fuel_j});
  if (by_distance.empty()) return std::nullopt;
  const std::size_t n = std::min<std::size_t>(3, by_distance.size());
  std::partial_sort(by_distance.begin(), by_distance.begin() + static_cast<long>(n),
                    by_distance.end());
  double top = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) top = std::max(top, by_distance[i].second);
  return top;
}

// Nominal candidate lines at space-filling (ΔE_b, m), scored by the committee's disagreement
// summed over the line's points. A line's points lie about where the committee's T_nom starts to
// rise along ΔE_f (the largest ΔE_f within kFlatBottomS of its minimum, at most the nearby
// lines' highest solved ΔE_f, nearby_top_fuel) as line_offsets says, shifted by the pool's third
// coordinate by up to ±0.2 % of the width, without
// those outside the box and those far up the rising branch: their predicted T_nom is more than
// far_rising_cap_s above the minimum. The fit only floors such laps (BranchOptions) and they
// are slow, noisy solves, so disagreement there is no reason to solve them.
std::vector<Line> score_lines(const AdaptiveOptions& o, const std::vector<MapFit>& committee,
                              const std::vector<SolvedLine>& solved, int round) {
  const AdaptiveDesign& d = o.design;
  const double cap = o.fit.nominal.branches.far_rising_cap_s;
  const DesignBox box{{d.battery_delta_j.min, d.mass_kg.min, -0.5},
                      {d.battery_delta_j.max, d.mass_kg.max, 0.5}};
  const auto pool = halton_design(box, static_cast<std::size_t>(d.candidates), 0,
                                  derive_seed(d.seed, kNominalPoolStream + round));
  const auto offsets = line_offsets(d.line_points);
  std::vector<Line> out;
  for (const auto& x : pool) {
    double t_min = std::numeric_limits<double>::infinity(), f_min = d.fuel_j.min;
    for (int k = 0; k < kLineSamples; ++k) {
      const double f = d.fuel_j.min + width(d.fuel_j) * k / (kLineSamples - 1);
      const double tk = mean(nominal_predictions(committee, f, x[0], x[1]));
      if (tk < t_min) {
        t_min = tk;
        f_min = f;
      }
    }
    // The rise: the largest sampled ΔE_f still on the flat bottom.
    double f_rise = f_min;
    for (int k = 0; k < kLineSamples; ++k) {
      const double f = d.fuel_j.min + width(d.fuel_j) * k / (kLineSamples - 1);
      if (f > f_rise && mean(nominal_predictions(committee, f, x[0], x[1])) <= t_min + kFlatBottomS)
        f_rise = f;
    }
    if (const auto top = nearby_top_fuel(solved, line_position(d, x[0], x[1])))
      f_rise = std::min(f_rise, *top);
    Line line{x[0], x[1], {}, 0.0};
    for (const double off : offsets) {
      const double f = f_rise + width(d.fuel_j) * (off + 0.004 * x[2]);
      if (f < d.fuel_j.min || f > d.fuel_j.max) continue;
      const auto t = nominal_predictions(committee, f, x[0], x[1]);
      if (cap > 0.0 && f > f_min && mean(t) > t_min + cap) continue;
      line.fuel_j.push_back(f);
      line.score += stddev(t);
    }
    if (!line.fuel_j.empty()) out.push_back(std::move(line));
  }
  return out;
}

// Greedy by score, as pick_spread, in (ΔE_b, m) normalised to the box: each line at least
// `min_distance` from every solved nominal point's (ΔE_b, m) and every earlier pick.
std::vector<Line> pick_lines(const AdaptiveDesign& d, std::vector<Line> pool,
                             const std::vector<MapInput>& taken, std::size_t count,
                             double min_distance) {
  std::stable_sort(pool.begin(), pool.end(),
                   [](const Line& a, const Line& b) { return a.score > b.score; });
  const auto at = [&](double b, double m) {
    return Eigen::Vector2d{(b - d.battery_delta_j.min) / width(d.battery_delta_j),
                           (m - d.mass_kg.min) / width(d.mass_kg)};
  };
  std::vector<Eigen::Vector2d> near;
  for (const MapInput& t : taken) near.push_back(at(t.battery_delta_j, t.mass_kg));
  std::vector<Line> out;
  std::vector<bool> used(pool.size(), false);
  for (double dist = min_distance; out.size() < count && dist > 1e-4; dist *= 0.5) {
    const double d2 = dist * dist;
    for (std::size_t i = 0; i < pool.size() && out.size() < count; ++i) {
      if (used[i]) continue;
      const Eigen::Vector2d x = at(pool[i].battery_delta_j, pool[i].mass_kg);
      bool far_enough = true;
      for (const Eigen::Vector2d& y : near)
        if ((x - y).squaredNorm() < d2) {
          far_enough = false;
          break;
        }
      if (!far_enough) continue;
      used[i] = true;
      near.push_back(x);
      out.push_back(pool[i]);
    }
  }
  return out;
}

// Battery-limit candidates scored by the disagreement of the whole map's T_lap.
std::vector<Scored> score_battery(const AdaptiveOptions& o, const std::vector<MapFit>& committee,
                                  int round) {
  std::vector<Scored> out;
  for (const MapInput& in :
       battery_inputs(o.design, static_cast<std::size_t>(o.design.candidates),
                      derive_seed(o.design.seed, kBatteryPoolStream + round))) {
    std::vector<double> t;
    for (const MapFit& fit : committee) t.push_back(map_lap_time_s(fit.map, in));
    out.push_back({in, stddev(t)});
  }
  return out;
}

// The committee: member k is fitted without the k-th fold of the points and measured on it.
// Nominal points fold by line (lines numbered in the order of their first point, line i in fold
// i mod committee), battery-limit points by their own order: a point's neighbours along its
// line are held out with it, so a member's error on its fold is the error of a map between
// lines, where a map built from lines is weakest, not that of a point between two fitted
// neighbours (a split by points, the fit's own, reads about a tenth of the error off-line).
struct Committee {
  std::vector<MapFit> fits;
  std::vector<MapMetrics> held_out;  // per member, on its fold
};

Committee fit_committee(const AdaptiveOptions& o, const std::vector<MapPoint>& points) {
  const int members = o.design.committee;
  std::vector<int> fold(points.size(), 0);
  std::map<std::pair<double, double>, int> line_of;
  int battery = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const MapPoint& p = points[i];
    if (p.nominal) {
      const auto [it, added] =
          line_of.try_emplace({p.battery_delta_j, p.mass_kg}, static_cast<int>(line_of.size()));
      fold[i] = it->second % members;
    } else {
      fold[i] = battery++ % members;
    }
  }
  // A fit needs 20 nominal laps: while a fold's complement has fewer, every member fits every
  // point and its error is its own split's (an optimistic estimate, but the only one there is).
  constexpr int kLeastNominalLaps = 20;
  std::vector<int> laps_without(static_cast<std::size_t>(members), 0);
  for (std::size_t i = 0; i < points.size(); ++i)
    if (points[i].nominal && points[i].is_lap())
      for (int k = 0; k < members; ++k) laps_without[static_cast<std::size_t>(k)] += fold[i] != k;
  if (*std::min_element(laps_without.begin(), laps_without.end()) < kLeastNominalLaps)
    std::fill(fold.begin(), fold.end(), -1);
  // The members are independent: fitted side by side (the map fit is pure computation and
  // shares nothing), so a round's fit costs about one member's wall time per core.
  std::vector<std::future<MapFit>> futures;
  std::vector<std::vector<MapPoint>> training(static_cast<std::size_t>(members));
  for (int k = 0; k < members; ++k)
    for (std::size_t i = 0; i < points.size(); ++i)
      if (fold[i] != k) training[static_cast<std::size_t>(k)].push_back(points[i]);
  for (int k = 0; k < members; ++k) {
    MapFitOptions fo = o.fit;
    fo.seed = derive_seed(o.design.seed, kCommitteeStream + static_cast<std::uint64_t>(k));
    const auto& train = training[static_cast<std::size_t>(k)];
    futures.push_back(
        std::async(std::launch::async, [&train, fo] { return fit_lap_time_map(train, fo); }));
  }
  Committee out;
  for (int k = 0; k < members; ++k) {
    out.fits.push_back(futures[static_cast<std::size_t>(k)].get());
    if (fold.empty() || fold.front() < 0) {
      out.held_out.push_back(out.fits.back().map.metrics);
      continue;
    }
    std::vector<bool> held(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) held[i] = fold[i] == k;
    out.held_out.push_back(map_metrics(out.fits.back().map, points, held));
  }
  return out;
}

std::string stop_text(AdaptiveStop stop, double estimate_s, double target_s, int solves,
                      int max_solves) {
  char text[200];
  switch (stop) {
    case AdaptiveStop::kTargetReached:
      std::snprintf(text, sizeof text, "estimated rmse %.4f s <= target %.4f s after %d solves",
                    estimate_s, target_s, solves);
      break;
    case AdaptiveStop::kBudgetSpent:
      std::snprintf(text, sizeof text,
                    "solve budget of %d spent; estimated rmse %.4f s (target %.4f s)", max_solves,
                    estimate_s, target_s);
      break;
    case AdaptiveStop::kCandidatesExhausted:
      std::snprintf(text, sizeof text,
                    "no candidate left to solve after %d solves; estimated rmse %.4f s", solves,
                    estimate_s);
      break;
    case AdaptiveStop::kCancelled:
      std::snprintf(text, sizeof text, "cancelled after %d solves", solves);
      break;
  }
  return text;
}

}  // namespace

std::vector<std::vector<double>> halton_design(const DesignBox& box, std::size_t count,
                                               std::size_t offset, std::uint64_t seed) {
  const int dims = box.dims();
  if (dims < 1 || dims > 8 || box.hi.size() != box.lo.size())
    throw InputError("box", "needs 1 to 8 dimensions with lo and hi each", "1 <= dims <= 8");
  FitRng rng(seed);
  std::vector<double> shift;
  for (int k = 0; k < dims; ++k) shift.push_back(rng.uniform01());
  std::vector<std::vector<double>> out;
  out.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    std::vector<double> x(static_cast<std::size_t>(dims));
    for (int k = 0; k < dims; ++k) {
      double u = radical_inverse(offset + i + 1, kPrimes[k]) + shift[static_cast<std::size_t>(k)];
      u -= std::floor(u);
      const auto kk = static_cast<std::size_t>(k);
      x[kk] = box.lo[kk] + (box.hi[kk] - box.lo[kk]) * u;
    }
    out.push_back(std::move(x));
  }
  return out;
}

MapFitOptions committee_fit_options() {
  MapFitOptions o;
  // One initialisation instead of three (each screened for 25 epochs) and an earlier stop: a
  // member's job is an error estimate and a prediction to compare with the others', and the
  // members' different seeds already are the restarts.
  o.nominal.lm.restarts = 1;
  o.nominal.lm.max_epochs = 200;
  o.battery.zeta_lm.restarts = 1;
  o.battery.zeta_lm.max_epochs = 150;
  // The paper's ζ_x only: fitting both forms and keeping the better doubles the battery fit.
  o.battery.zeta_form = BatteryZetaForm::kPaper;
  return o;
}

const char* adaptive_stop_name(AdaptiveStop stop) {
  switch (stop) {
    case AdaptiveStop::kTargetReached:
      return "target_reached";
    case AdaptiveStop::kBudgetSpent:
      return "budget_spent";
    case AdaptiveStop::kCandidatesExhausted:
      return "candidates_exhausted";
    case AdaptiveStop::kCancelled:
      return "cancelled";
  }
  return "unknown";
}

const std::vector<LimitRow<AdaptiveOptions>>& adaptive_options_limit_table() {
  using O = AdaptiveOptions;
  static const std::vector<LimitRow<O>> table = {
      {{"target_rmse_s", "s", 0.0, 10.0, false, true, false,
        "a lap-time error; 0 would never stop before the budget"},
       [](const O& o) { return o.target_rmse_s; }},
      {{"max_solves", "1", 1.0, 100000.0, true, true, false,
        "lap solves of one build (the paper grid has 17 880 points)"},
       [](const O& o) { return static_cast<double>(o.max_solves); }},
      {{"design.initial_nominal", "1", 20.0, 20000.0, true, true, false,
        "the map fit needs at least 20 nominal points"},
       [](const O& o) { return static_cast<double>(o.design.initial_nominal); }},
      {{"design.initial_battery", "1", 0.0, 20000.0, true, true, false,
        "battery-limit points of the initial design (0: no battery correction)"},
       [](const O& o) { return static_cast<double>(o.design.initial_battery); }},
      {{"design.line_points", "1", 1.0, 1000.0, true, true, false,
        "nominal points per line along ΔE_f"},
       [](const O& o) { return static_cast<double>(o.design.line_points); }},
      {{"design.batch_nominal", "1", 1.0, 10000.0, true, true, false,
        "nominal points chosen per round"},
       [](const O& o) { return static_cast<double>(o.design.batch_nominal); }},
      {{"design.batch_battery", "1", 0.0, 10000.0, true, true, false,
        "battery-limit points chosen per round"},
       [](const O& o) { return static_cast<double>(o.design.batch_battery); }},
      {{"design.committee", "1", 2.0, 16.0, true, true, false,
        "fits per round: a disagreement needs two, each costs a fit"},
       [](const O& o) { return static_cast<double>(o.design.committee); }},
      {{"design.candidates", "1", 10.0, 200000.0, true, true, false,
        "candidates scored per round and data set"},
       [](const O& o) { return static_cast<double>(o.design.candidates); }},
      {{"design.min_distance", "1", 0.0, 1.0, true, true, false,
        "in inputs normalised to the box, whose diagonal is at most 2"},
       [](const O& o) { return o.design.min_distance; }},
      {{"design.battery_window_j", "J", 0.0, 20e6, false, true, false,
        "the battery window of eqs. (10)-(11)"},
       [](const O& o) { return o.design.battery_window_j; }},
  };
  return table;
}

std::vector<FieldProblem> AdaptiveOptions::problems() const {
  std::vector<FieldProblem> out;
  apply_limits(adaptive_options_limit_table(), *this, {}, "", out);
  const auto box = [&](const char* name, const InputRange& r) {
    if (!(std::isfinite(r.min) && std::isfinite(r.max) && r.max > r.min))
      out.push_back(
          {std::string("design.") + name, "must be a finite range with max > min", "min < max"});
  };
  box("fuel_j", design.fuel_j);
  box("battery_delta_j", design.battery_delta_j);
  box("mass_kg", design.mass_kg);
  if (!(design.fuel_j.min > 0.0)) out.push_back({"design.fuel_j", "must be positive", "min > 0"});
  if (!(design.mass_kg.min > 0.0)) out.push_back({"design.mass_kg", "must be positive", "min > 0"});
  const int battery = design.initial_battery + design.batch_battery;
  if (battery > 0) {
    box("battery_set_delta_j", design.battery_set_delta_j);
    box("battery_init_j", design.battery_init_j);
    if (design.battery_fuel_j.empty() || design.battery_mass_kg.empty())
      out.push_back({"design.battery_fuel_j", "battery-limit points need a ΔE_f and an m value",
                     "at least one each"});
  }
  return out;
}

void AdaptiveOptions::validate() const {
  auto p = problems();
  if (!p.empty()) throw InputError(std::move(p));
}

std::vector<SamplePoint> initial_design(const AdaptiveDesign& d) {
  std::vector<SamplePoint> out;
  // Lines at the four corners of the (ΔE_b, m) box, where a fit would otherwise extrapolate the
  // kink's position, then at space-filling (ΔE_b, m); each over the whole ΔE_f range at an even
  // spacing shifted by the design's third coordinate, so that the lines together cover ΔE_f
  // densely.
  const int per_line = std::max(1, d.line_points);
  const auto lines = static_cast<std::size_t>(lines_of(d.initial_nominal, per_line));
  const DesignBox box{{d.battery_delta_j.min, d.mass_kg.min, 0.0},
                      {d.battery_delta_j.max, d.mass_kg.max, 1.0}};
  std::vector<std::vector<double>> at;
  const std::size_t corners = lines >= 8 ? 4 : 0;
  for (std::size_t c = 0; c < corners; ++c)
    at.push_back({c & 1 ? d.battery_delta_j.max : d.battery_delta_j.min,
                  c & 2 ? d.mass_kg.max : d.mass_kg.min, radical_inverse(c + 1, 2)});
  for (auto& x : halton_design(box, lines - corners, 0, derive_seed(d.seed, kNominalDesignStream)))
    at.push_back(std::move(x));
  for (const auto& x : at)
    for (int k = 0; k < per_line; ++k) {
      const double f = d.fuel_j.min + width(d.fuel_j) * (k + x[2]) / per_line;
      out.push_back({static_cast<std::int64_t>(out.size()), true, {f, x[0], x[1], 0.0}});
      out.back().input.battery_init_j = d.nominal_battery_init_j;
    }
  // The battery-limit set starts at the edges of E_b,init: a map's E_b,init range is that of its
  // battery data (MapRanges), a race starts from a full store (or an empty one), and a Halton
  // point never lies on the box's edge, so without them a race from 4 MJ would be outside the
  // map. At each edge, the extremes of ΔE_b and ΔE_b = 0 where the lap stays in the window.
  std::vector<MapInput> battery;
  const std::size_t combos = d.battery_fuel_j.size() * d.battery_mass_kg.size();
  const auto wanted = static_cast<std::size_t>(std::max(d.initial_battery, 0));
  for (const double init_j : {d.battery_init_j.max, d.battery_init_j.min})
    for (const double delta_j : {d.battery_set_delta_j.min, d.battery_set_delta_j.max, 0.0}) {
      if (battery.size() >= wanted || !admissible(d, delta_j, init_j)) continue;
      if (delta_j < d.battery_set_delta_j.min || delta_j > d.battery_set_delta_j.max) continue;
      const std::size_t k = battery.size() % combos;
      battery.push_back({d.battery_fuel_j[k % d.battery_fuel_j.size()], delta_j,
                         d.battery_mass_kg[k / d.battery_fuel_j.size()], init_j});
    }
  if (battery.size() < wanted)
    for (const MapInput& in :
         battery_inputs(d, wanted - battery.size(), derive_seed(d.seed, kBatteryDesignStream)))
      battery.push_back(in);
  for (const MapInput& in : battery)
    out.push_back({static_cast<std::int64_t>(out.size()), false, in});
  return out;
}

AdaptiveResult run_adaptive_sampling(const AdaptiveOptions& o, const AdaptiveSolve& solve,
                                     const AdaptiveRoundCallback& on_round) {
  o.validate();
  const AdaptiveDesign& d = o.design;
  AdaptiveResult result;
  int solves = 0;  // chosen points the solver ran on
  const auto solve_batch = [&](const std::vector<SamplePoint>& batch) {
    // A batch is solved in order, in pieces of at most the budget left (as if each point cost a
    // solve), until the budget is spent or the batch ends: picks are in score order, so what a
    // budget solves of a batch is a prefix of what a larger one solves, a continuation with a
    // larger budget solves the rest, and a build resumed with a smaller budget than it ran with
    // replays a prefix of its own stored points. Points stored without a solve (a line skipped
    // up the rising branch) spend none of it.
    int added = 0, solved = 0;
    std::size_t next = 0;
    while (next < batch.size()) {
      const auto left = static_cast<std::size_t>(std::max(0, o.max_solves - solves));
      if (left == 0) break;  // spent: the round's check stops the loop
      const std::size_t take = std::min(left, batch.size() - next);
      const std::vector<SamplePoint> piece(
          batch.begin() + static_cast<std::ptrdiff_t>(next),
          batch.begin() + static_cast<std::ptrdiff_t>(next + take));
      next += take;
      std::vector<MapPoint> answers = solve(piece);
      if (answers.size() != piece.size())
        throw std::logic_error("adaptive sampling: the solve callback answered " +
                               std::to_string(answers.size()) + " of " +
                               std::to_string(piece.size()) + " points");
      for (std::size_t i = 0; i < piece.size(); ++i) {
        answers[i].nominal = piece[i].nominal;  // the data set is the design's, whatever came back
        const int one = answers[i].solved() ? 1 : 0;
        solved += one;
        solves += one;
        result.chosen.push_back(piece[i]);
        result.points.push_back(answers[i]);
      }
      added += static_cast<int>(piece.size());
    }
    return std::pair{added, solved};
  };

  auto [new_points, new_solves] = solve_batch(initial_design(d));
  for (int round = 0;; ++round) {
    AdaptiveRound r;
    r.round = round;
    r.new_points = new_points;
    r.solves = solves;
    r.chosen = static_cast<int>(result.chosen.size());
    for (const MapPoint& p : result.points) r.ok_points += p.ok ? 1 : 0;
    const auto fit_started = std::chrono::steady_clock::now();
    const Committee fitted = fit_committee(o, result.points);
    const std::vector<MapFit>& committee = fitted.fits;
    r.fit_time_s = seconds_since(fit_started);
    std::vector<double> nominal, full;
    for (const MapMetrics& m : fitted.held_out) {
      nominal.push_back(m.rmse_nominal_s);
      full.push_back(m.rmse_full_s);
    }
    r.rmse_nominal_s = mean(nominal);
    r.rmse_full_s = mean(full);
    r.estimate_s = std::max(r.rmse_nominal_s, r.rmse_full_s);
    result.estimate_s = r.estimate_s;

    std::optional<AdaptiveStop> stop;
    if (r.estimate_s <= o.target_rmse_s)
      stop = AdaptiveStop::kTargetReached;
    else if (r.solves >= o.max_solves)
      stop = AdaptiveStop::kBudgetSpent;
    else if (round > 0 && new_solves == 0)
      stop = AdaptiveStop::kCandidatesExhausted;  // the last batch was stored without a solve

    std::vector<SamplePoint> batch;
    if (!stop) {
      const auto select_started = std::chrono::steady_clock::now();
      std::vector<MapInput> taken_nominal, taken_battery;
      for (const SamplePoint& s : result.chosen)
        (s.nominal ? taken_nominal : taken_battery).push_back(s.input);
      // Both sets' picks, interleaved in the batches' proportion: a batch the budget cuts (to
      // its first points) keeps that proportion and stays a prefix of the full batch.
      const auto lines = pick_lines(
          d, score_lines(o, committee, solved_lines(d, result.points), round), taken_nominal,
          static_cast<std::size_t>(lines_of(d.batch_nominal, d.line_points)), d.min_distance);
      const auto battery_picks =
          d.batch_battery > 0
              ? pick_spread(d, false, score_battery(o, committee, round), taken_battery,
                            static_cast<std::size_t>(d.batch_battery), d.min_distance)
              : std::vector<MapInput>{};
      // Lines whole, each ascending in ΔE_f, with the battery-limit picks between them.
      std::vector<std::pair<double, std::vector<SamplePoint>>> order;
      for (std::size_t i = 0; i < lines.size(); ++i) {
        std::vector<SamplePoint> points;
        for (const double f : lines[i].fuel_j)
          points.push_back(
              {0, true, {f, lines[i].battery_delta_j, lines[i].mass_kg, d.nominal_battery_init_j}});
        order.push_back(
            {(static_cast<double>(i) + 0.5) / static_cast<double>(lines.size()), points});
      }
      for (std::size_t i = 0; i < battery_picks.size(); ++i)
        order.push_back({(static_cast<double>(i) + 0.5) / static_cast<double>(battery_picks.size()),
                         {{0, false, battery_picks[i]}}});
      std::stable_sort(order.begin(), order.end(),
                       [](const auto& a, const auto& b) { return a.first < b.first; });
      for (auto& [key, points] : order)
        for (SamplePoint& point : points) {
          point.index = static_cast<std::int64_t>(result.chosen.size() + batch.size());
          batch.push_back(point);
        }
      r.select_time_s = seconds_since(select_started);
      if (batch.empty()) stop = AdaptiveStop::kCandidatesExhausted;
    }
    result.rounds.push_back(r);
    if (on_round && on_round(r) && !stop) stop = AdaptiveStop::kCancelled;
    if (stop) {
      result.stop = *stop;
      result.stop_reason = stop_text(*stop, r.estimate_s, o.target_rmse_s, r.solves, o.max_solves);
      return result;
    }
    std::tie(new_points, new_solves) = solve_batch(std::move(batch));
  }
}

}  // namespace pitwall::engine
