#pragma once
// Corner apexes of a closed-lap speed profile: its local minima, with ripples filtered out.
#include <cstddef>
#include <vector>

namespace pitwall::engine::qss {

// Indices of the local minima of the periodic sequence v, in order. A minimum (or the first
// sample of a flat minimum) counts if v rises by at least `prominence` on both sides before
// reaching a lower value (or going all the way round). A constant profile has one apex, at 0.
std::vector<std::size_t> find_apexes(const std::vector<double>& v, double prominence);

}  // namespace pitwall::engine::qss
