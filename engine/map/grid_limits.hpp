#pragma once
// The valid ranges of a map grid's axes (engine/model/limits.hpp). A grid (api/map_grid.hpp)
// gives each axis of a lap-time map's data (Delta E_f, Delta E_b, m, E_b,init; paper §V) as
// numbers and ranges {from, to, count}: count values evenly spaced from `from` to `to`, both
// ends included, so a range has at least two. An axis held at one value is that number alone
// (e.g. [83.83]): the map is fitted over the other axes at that value.
#include <vector>

#include "engine/model/limits.hpp"

namespace pitwall::engine {

// The most values an axis may hold, ranges and numbers together.
inline constexpr int kGridAxisValuesMax = 10000;

struct GridAxisRange {
  int count = 2;

  std::vector<FieldProblem> problems(const FieldNamer& namer = {}) const;
};

inline const std::vector<LimitRow<GridAxisRange>>& grid_axis_range_limit_table() {
  static const std::vector<LimitRow<GridAxisRange>> table = {
      {{"count", "1", 2.0, kGridAxisValuesMax, true, true, false,
        "a range holds both its ends (from < to); one value is a number, not a range"},
       [](const GridAxisRange& r) { return static_cast<double>(r.count); }},
  };
  return table;
}

inline std::vector<FieldProblem> GridAxisRange::problems(const FieldNamer& namer) const {
  std::vector<FieldProblem> out;
  apply_limits(grid_axis_range_limit_table(), *this, namer, "", out);
  return out;
}

}  // namespace pitwall::engine
