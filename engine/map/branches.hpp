#pragma once
// Assignment of nominal points to the two branches of eq. (58): N1 fits the falling branch
// (more fuel, lower lap time), N2 the rising branch past the kink where burning all the fuel
// costs lap time (Fig. 8).
//
// On a grid: for each line of constant (ΔE_b, m) with at least min_line_points distinct ΔE_f,
// the kink is the ΔE_f of the line's minimal lap time; points below it go to N1, points above
// it to N2, the point at the kink to both.
// A line's point right of its kink more than BranchOptions::far_rising_cap_s slower than the
// kink is *far*: its floor (kink lap time + cap) is what the fit holds the map at or above.
// A lower-bound point (MapPoint::lower_bound, not solved) is always far: its floor is its bound,
// or the kink + cap if that is lower; it never sets a line's kink.
// Off a grid (a point whose (ΔE_b, m) line is too short): the sign of the local slope
// dT/dΔE_f of a least-squares plane through the point's `neighbours` nearest neighbours
// (distances in inputs scaled to their data range): < 0 -> N1, > 0 -> N2, 0 -> both; a point
// with a gradient (MapPoint::has_gradient) uses the sign of its own dT/dΔE_f instead.
// Such a rising point is far when its lap time exceeds by more than far_rising_cap_s an
// estimate from above of its (ΔE_b, m)'s kink lap time: the least first-order transport
// T_j + dT/dΔE_b,j (ΔE_b - ΔE_b,j) + dT/dm_j (m - m_j) over the `neighbours` falling points j
// with a gradient nearest in (ΔE_b, m). Without such points no point off the lines is far.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/map/map_fit_options.hpp"
#include "engine/map/map_point.hpp"

namespace pitwall::engine {

enum class Branch : std::uint8_t { kFalling = 1, kRising = 2, kBoth = 3 };

inline bool on_falling(Branch b) {
  return b == Branch::kFalling || b == Branch::kBoth;
}
inline bool on_rising(Branch b) {
  return b == Branch::kRising || b == Branch::kBoth;
}

struct BranchAssignment {
  std::vector<Branch> branch;  // one per point
  // One per point: the floor of a far rising point (its line's kink lap time + cap), NaN for
  // every other point.
  std::vector<double> far_floor_s;
  std::size_t far = 0;          // far rising points
  std::size_t lines = 0;        // lines of constant (ΔE_b, m) used
  std::size_t on_lines = 0;     // points assigned by their line's kink
  std::size_t by_slope = 0;     // points assigned by the local-slope rule
  std::size_t by_gradient = 0;  // of which by their own dT/dΔE_f (MapPoint::gradient)
};

// Groups points into lines of constant (ΔE_b, m) (equal to 1e-6 of the data range), each line
// sorted by ΔE_f. Lines with fewer than min_points points are left out.
std::vector<std::vector<std::size_t>> constant_lines(const std::vector<MapPoint>& points,
                                                     std::size_t min_points);

inline bool is_far(const BranchAssignment& a, std::size_t i) {
  return !std::isnan(a.far_floor_s[i]);
}

BranchAssignment assign_branches(const std::vector<MapPoint>& points, const BranchOptions& options);

}  // namespace pitwall::engine
