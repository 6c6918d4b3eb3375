#pragma once
// MUMPS as Ipopt's linear solver, with its analysis kept across Ipopt runs.
//
// Ipopt 3.11's own MUMPS interface orders and analyses the KKT matrix at the start of every
// Ipopt run: SCOTCH's nested dissection plus MUMPS's symbolic factorisation, 0.04-0.1 s for the
// Bahrain lap at 5 m, a sixth of a warm-started solve and more of a short one, although every
// run of one lap layout has the same sparsity pattern. Ipopt has no option to keep it, but its
// linear-solver loader takes the HSL MA27 routines as function pointers (HSLLoader.h,
// LSL_setMA27). This file supplies those four routines (ma27id/ad/bd/cd) implemented with MUMPS:
// "analyse" looks the pattern up in a small cache and analyses only a new one, "factorise" and
// "solve" are MUMPS's numerical phases with the settings Ipopt's MUMPS interface uses (no
// scaling, ICNTL(13) = 1 so that INFOG(12) is the inertia Ipopt checks). With
// `eliminate_slacks` off nothing is solved differently: same library, ordering and pivoting; only
// the repeated analysis goes. With it on (the default) the slack rows of Ipopt's augmented
// system are eliminated exactly before the rest is factorised (slack_elimination.hpp): half
// the factorisation's work, the same inertia. With `frontal` on (the default) the reduced
// system is factorised by frontal_ldlt.hpp instead of MUMPS (its band suits one sliding front;
// MUMPS's cost on it is per-front overhead); MUMPS remains the option and the fallback for values
// the slack elimination refuses. The name stays: the file is still the MA27 hook, and MUMPS's
// analysis is still what it caches when MUMPS is used.
//
// One solve per process (engine/model/ipopt_guard.hpp) is also what this relies on: the cache
// is process-wide and unlocked.
#include <cstddef>

namespace Ipopt {
class OptionsList;
}

namespace pitwall::engine::cached_mumps {

struct Settings {
  int pivot_order = 7;  // MUMPS ICNTL(7): 0 AMD, 2 AMF, 4 PORD, 5 METIS, 6 QAMD, 7 automatic
  int mem_percent = 5;  // ICNTL(14), doubled on MUMPS's "not enough memory" errors
  // Patterns kept (least recently used dropped): a lap solve has one per brake phase.
  std::size_t cached_patterns = 4;
  // Eliminate the augmented system's slack rows before MUMPS (engine/model/slack_elimination.hpp):
  // the same system, solved exactly, with the same inertia.
  bool eliminate_slacks = true;
  // Factorise with the frontal LDLᵀ (engine/model/frontal_ldlt.hpp) instead of MUMPS: the same
  // threshold pivoting on one front sliding along the band; MUMPS stays the fallback.
  bool frontal = true;
};

struct Counters {
  long analyses = 0;         // patterns ordered and analysed
  long reused_analyses = 0;  // Ipopt runs that found their pattern analysed
  long factorizations = 0;
  long reduced_factorizations = 0;  // of those, with the slack rows eliminated
  long frontal_factorizations = 0;  // of those, by the frontal LDLᵀ
  long solves = 0;
};

// Sets the Ipopt options that select this solver (linear_solver ma27 through the loader, no
// MC19 scaling, MUMPS's default pivot tolerances) and installs the routines; idempotent.
// `settings` apply to patterns analysed from now on.
void select(Ipopt::OptionsList& options, const Settings& settings = {});

Counters counters();
// Drops every cached analysis (tests; a long-lived process never needs it).
void clear();

}  // namespace pitwall::engine::cached_mumps
