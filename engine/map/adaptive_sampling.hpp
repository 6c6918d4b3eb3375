#pragma once
// Adaptive sampling of a lap-time map's data (§V): instead of solving a fixed grid, solve a
// space-filling initial design, then, round by round, fit a committee of maps on what is solved
// and solve next where the committee disagrees most, until the committee's held-out error
// reaches a target or the solve budget is spent.
//
// The loop is pure: the caller solves a batch of points (a map build solves them in worker
// processes and stores them) through a callback. Everything it chooses follows from the solved
// points alone (the design is a shifted Halton sequence from a seed, the fits are
// deterministic), so a build that stops at any moment and restarts with the points it stored
// chooses the same points again: that is what makes an adaptive build resumable. Points are
// numbered in the order they are chosen (round by round), so an index names the same point in
// every run, and a larger budget continues the same sequence.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "engine/map/lap_time_map.hpp"
#include "engine/map/map_fit_options.hpp"
#include "engine/map/map_point.hpp"
#include "engine/model/limits.hpp"

namespace pitwall::engine {

// ---- Space-filling designs -------------------------------------------------------------------

// A box of `dims` inputs: lo[d] <= x_d <= hi[d].
struct DesignBox {
  std::vector<double> lo;
  std::vector<double> hi;
  int dims() const { return static_cast<int>(lo.size()); }
};

// `count` points of the Halton sequence in bases 2, 3, 5, ... (one per dimension, at most 8),
// from its `offset`-th element, each coordinate shifted by a uniform random amount modulo 1
// (a Cranley-Patterson rotation from `seed`, FitRng) and scaled to the box. The shift keeps the
// low discrepancy and removes the sequence's fixed points on the box's edges; different seeds
// give independent designs. Deterministic. Each row is one point.
std::vector<std::vector<double>> halton_design(const DesignBox& box, std::size_t count,
                                               std::size_t offset, std::uint64_t seed);

// ---- The adaptive design ---------------------------------------------------------------------

// Where and how densely to sample: what identifies an adaptive build (with the build's inputs),
// so none of it may change between a build and its continuation.
struct AdaptiveDesign {
  // The nominal data set's box (no battery path bounds): ΔE_f, ΔE_b, m.
  InputRange fuel_j{58e6, 100e6};
  InputRange battery_delta_j{-4e6, 2e6};
  InputRange mass_kg{752.0, 862.0};
  double nominal_battery_init_j = 2e6;  // E_b,init of nominal points (irrelevant without bounds)
  // The battery-limit set (with the bounds (40)-(41)): ΔE_b x E_b,init at each of these ΔE_f
  // and m values (a grid's battery set's), cycled through. Points whose lap cannot start and
  // end inside the battery window [0, battery_window_j] are not sampled (eqs. 10-11).
  std::vector<double> battery_fuel_j{83.83e6};
  std::vector<double> battery_mass_kg{807.0};
  InputRange battery_set_delta_j{-3e6, 2e6};
  InputRange battery_init_j{0.0, 4e6};
  double battery_window_j = 4e6;
  // Nominal points come as lines along ΔE_f at one (ΔE_b, m), as a grid's do: a build solves a
  // line as a warm-started chain up ΔE_f that stops on the rising branch of Fig. 8 (after a
  // failure past the kink, or with a tangent bound once a lap prices fuel above 1 / P_f,max),
  // so its points past the stop cost no solve. The initial design's lines (at space-filling
  // (ΔE_b, m)) span the box's ΔE_f evenly, each shifted by its own fraction of the spacing;
  // a round's lines sit where the committee disagrees, their ΔE_f dense about the committee's
  // minimum along the line (the kink, where a map's error is: the sensitivities carry the
  // smooth falling branch). Each set's size in points is divided into lines of this many.
  int line_points = 10;
  // Sizes: the initial design, then each round's batch, of each set.
  int initial_nominal = 160;
  int initial_battery = 40;
  int batch_nominal = 40;
  int batch_battery = 8;
  // Fits per round, each with its own seed (split and initialisation), member k fitted without
  // the k-th fold of the lines (and battery-limit points) and measured on it.
  int committee = 3;
  // Candidates scored per round and set: a denser space-filling set than the batch.
  int candidates = 3000;
  // The least distance, in inputs normalised to the box, from a picked point to every solved
  // and already picked point of its set (halved while a batch cannot be filled), so that a
  // batch spreads instead of piling up where the disagreement peaks.
  double min_distance = 0.04;
  std::uint64_t seed = 2023;
};

// The committee's fits: cheaper than a map's final fit (one LM initialisation, fewer epochs),
// since a round's fits only decide where to solve next and estimate the error.
MapFitOptions committee_fit_options();

struct AdaptiveOptions {
  AdaptiveDesign design;
  double target_rmse_s = 0.03;  // stop once the committee's held-out error is at most this
  // Stop once this many points cost a solve (failed ones count; points a build stored without
  // solving them, MapPoint::solved() false, do not).
  int max_solves = 420;
  MapFitOptions fit = committee_fit_options();  // seeds are derived per member from design.seed

  std::vector<FieldProblem> problems() const;
  // Throws InputError naming every field out of range and its limit.
  void validate() const;
};

// One point to solve: its index (selection order), its data set and its inputs.
// The valid ranges of AdaptiveOptions' numbers (engine/model/limits.hpp), named by their field
// ("design.batch_nominal", "target_rmse_s", ...).
const std::vector<LimitRow<AdaptiveOptions>>& adaptive_options_limit_table();

struct SamplePoint {
  std::int64_t index = 0;
  bool nominal = true;
  MapInput input;
};

struct AdaptiveRound {
  int round = 0;       // 0: the initial design
  int solves = 0;      // points solved so far (this round's included; failed count)
  int chosen = 0;      // points chosen so far, solved or not
  int new_points = 0;  // chosen in this round
  int ok_points = 0;   // of all chosen so far: answered laps the fits use
  // Committee means of the members' errors on their held-out folds after this round's fit.
  double rmse_nominal_s = 0.0;
  double rmse_full_s = 0.0;
  double estimate_s = 0.0;     // max of the two: what the stop rule compares with the target
  double fit_time_s = 0.0;     // the committee's fits (wall clock)
  double select_time_s = 0.0;  // scoring and picking the next batch
};

enum class AdaptiveStop : std::uint8_t {
  kTargetReached,
  kBudgetSpent,
  kCandidatesExhausted,
  kCancelled
};
const char* adaptive_stop_name(AdaptiveStop stop);  // "target_reached", ...

struct AdaptiveResult {
  std::vector<SamplePoint> chosen;  // in index order
  std::vector<MapPoint> points;     // their answers, same order
  std::vector<AdaptiveRound> rounds;
  AdaptiveStop stop = AdaptiveStop::kBudgetSpent;
  std::string stop_reason;
  double estimate_s = 0.0;  // the last round's
};

// Solves a batch (in the given order) and returns one MapPoint per point, same order (a failed
// solve: ok == false; a point stored without a solve: skipped or lower_bound).
using AdaptiveSolve = std::function<std::vector<MapPoint>(const std::vector<SamplePoint>&)>;
// Called after each round's fit; returning true stops the loop (kCancelled) before the next
// batch is solved.
using AdaptiveRoundCallback = std::function<bool(const AdaptiveRound&)>;

AdaptiveResult run_adaptive_sampling(const AdaptiveOptions& options, const AdaptiveSolve& solve,
                                     const AdaptiveRoundCallback& on_round = {});

// The pieces of a round, exposed for tests.
// The initial design: initial_nominal / line_points lines of line_points nominal points each
// (ascending ΔE_f per line), then `initial_battery` admissible battery-limit points, numbered
// from 0.
std::vector<SamplePoint> initial_design(const AdaptiveDesign& design);

}  // namespace pitwall::engine
