#pragma once
// What a lap solve's answer is computed by, as one string: the SHA-256 of the sources of the
// libraries that define it (engine/model, engine/track, engine/qss, engine/lap: the car and
// track models, the QSS initial guess, the NLP (14)-(55) and its solver, and so the lap
// solver's default options in engine/lap/lap_problem.hpp) and of the Ipopt version they are
// built against. CMake computes it at build time (engine/revision/CMakeLists.txt) and again
// whenever one of those files changes.
//
// Any edit of those files changes it, a comment included, so a revision differing from a
// stored map's is not an error: it says that the map was built by other code, not that its
// answers changed. Re-solving the map's points decides that (docs/maps.md, "Shipped maps and
// staleness").
#include <string_view>

namespace pitwall::engine {

// "sha256:" and 64 hex digits.
std::string_view lap_solver_revision();

}  // namespace pitwall::engine
