#pragma once
// Corner apexes of a closed-lap speed profile: its local minima, with ripples filtered out.
#include <cstddef>
#include <vector>

namespace pitwall::engine::qss {

// Which sample of a flat minimum (equal speeds over several samples, as on an arc the QSS drives
// at its grip limit) is the apex.
enum class FlatApex {
  kFirst,  // where the speed stops falling (the QSS and the lap comparison)
  kLast,   // where it starts rising again (the lap report's corners)
};

// Indices of the local minima of the periodic sequence v, in order. A minimum (one sample of a
// flat minimum, `flat`) counts if v rises by at least `prominence` on both sides before
// reaching a lower value (or going all the way round). A constant profile has one apex, at 0.
std::vector<std::size_t> find_apexes(const std::vector<double>& v, double prominence,
                                     FlatApex flat = FlatApex::kFirst);

}  // namespace pitwall::engine::qss
