#include "engine/model/cached_mumps.hpp"

#include "engine/model/frontal_ldlt.hpp"
#include "engine/model/slack_elimination.hpp"

#include <HSLLoader.h>
#include <dmumps_c.h>
#include <IpOptionsList.hpp>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <list>
#include <memory>
#include <vector>

namespace pitwall::engine::cached_mumps {
namespace {

constexpr MUMPS_INT kUseCommWorld = -987654;  // sequential MUMPS's "no MPI communicator"
constexpr ipfint kMagic = 0x50774d55;         // marks our handle in Ipopt's MA27 work arrays

// One MUMPS instance with the pattern it was analysed for (MUMPS keeps pointers to the pattern
// and the values, so they live here) and the factors between "factorise" and "solve".
struct Mumps {
  std::vector<MUMPS_INT> irn, jcn;
  std::vector<double> values;
  DMUMPS_STRUC_C id{};
  bool alive = false;

  Mumps() = default;
  Mumps(const Mumps&) = delete;
  Mumps& operator=(const Mumps&) = delete;
  ~Mumps() {
    if (!alive) return;
    id.job = -2;
    dmumps_c(&id);
  }
  // Ordered and analysed (JOB = 1) with the controls of Ipopt 3.11's MumpsSolverInterface and
  // the lap solver's options (docs/lap-solver.md). Returns MUMPS's INFOG(1) (0 on success).
  int analyse(int n, const Settings& s);
  // Numerical factorisation of `values` (JOB = 2); returns INFOG(1).
  int factorise(double pivot_tolerance);
  // Solves in place with the last factors (JOB = 3); returns INFOG(1).
  int solve(double* rhs);
  int negative_pivots() const { return id.infog[11]; }
};

// One analysed KKT pattern: the slack rows eliminated (engine/model/slack_elimination.hpp) and
// the reduced system analysed, for the frontal LDLᵀ or MUMPS (`reduced.values` holds the
// reduced values either way); the full system analysed too, on first need, for values the slack
// elimination refuses (no valid pivot).
struct Pattern {
  std::uint64_t hash = 0;
  int pivot_order = 7;
  std::vector<MUMPS_INT> irn, jcn;  // the full pattern, as Ipopt passed it (the cache key)
  int n = 0;
  bool eliminate_slacks = true;              // as asked (Settings), part of the cache key
  std::unique_ptr<SlackElimination> slacks;  // null: not asked, or no slack rows found
  Mumps reduced;                             // the reduced system (or the full one if no slacks)
  std::unique_ptr<FrontalLdlt> frontal;      // instead of `reduced`'s MUMPS, if asked
  std::unique_ptr<Mumps> full;               // fallback, analysed on first need
  std::vector<double> reduced_rhs;
  bool last_full = false;  // the last factorisation was the fallback's
  ipfint handle = 0;
};

struct Cache {
  Settings settings;
  Counters counters;
  std::list<std::unique_ptr<Pattern>> patterns;  // most recently used first
  ipfint next_handle = 1;
};

Cache& cache() {
  static Cache c;
  return c;
}

std::uint64_t pattern_hash(ipfint n, ipfint nz, const ipfint* irn, const ipfint* jcn) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a
  auto mix = [&h](std::uint64_t v) {
    h ^= v;
    h *= 1099511628211ull;
  };
  mix(static_cast<std::uint64_t>(n));
  mix(static_cast<std::uint64_t>(nz));
  for (ipfint k = 0; k < nz; ++k) mix((static_cast<std::uint64_t>(irn[k]) << 32) ^ jcn[k]);
  return h;
}

bool same_pattern(const Pattern& p, std::uint64_t hash, const Settings& s, ipfint n, ipfint nz,
                  const ipfint* irn, const ipfint* jcn) {
  return p.hash == hash && p.pivot_order == s.pivot_order &&
         p.eliminate_slacks == s.eliminate_slacks && (p.frontal != nullptr) == s.frontal &&
         p.n == n && p.irn.size() == static_cast<std::size_t>(nz) &&
         std::equal(irn, irn + nz, p.irn.begin()) && std::equal(jcn, jcn + nz, p.jcn.begin());
}

Pattern* find_handle(ipfint handle) {
  for (auto& p : cache().patterns)
    if (p->handle == handle) return p.get();
  return nullptr;
}

int Mumps::analyse(int n, const Settings& s) {
  id.sym = 2;  // general symmetric (indefinite)
  id.par = 1;
  id.job = -1;
  id.comm_fortran = kUseCommWorld;
  dmumps_c(&id);
  alive = true;
  id.icntl[0] = id.icntl[1] = id.icntl[2] = id.icntl[3] = 0;  // silent
  id.icntl[5] = 0;  // ICNTL(6): no permutation to a zero-free diagonal (no values yet)
  id.icntl[6] = s.pivot_order;
  id.icntl[7] = 0;   // ICNTL(8): no scaling (the NLP is scaled by construction)
  id.icntl[9] = 0;   // ICNTL(10): no iterative refinement (Ipopt refines itself)
  id.icntl[12] = 1;  // ICNTL(13): root factorised sequentially, so INFOG(12) is the inertia
  id.icntl[13] = s.mem_percent;
  id.n = n;
  id.nnz = static_cast<MUMPS_INT8>(irn.size());
  id.irn = irn.data();
  id.jcn = jcn.data();
  values.assign(irn.size(), 0.0);
  id.a = values.data();
  id.job = 1;
  dmumps_c(&id);
  return id.infog[0];
}

int Mumps::factorise(double pivot_tolerance) {
  id.cntl[0] = pivot_tolerance;  // Ipopt's current pivot tolerance (raised on bad solves)
  id.job = 2;
  dmumps_c(&id);
  for (int attempt = 0; attempt < 20 && (id.infog[0] == -8 || id.infog[0] == -9); ++attempt) {
    id.icntl[13] *= 2;  // more working memory, as Ipopt's MUMPS interface does
    dmumps_c(&id);
  }
  return id.infog[0];
}

int Mumps::solve(double* rhs) {
  id.rhs = rhs;
  id.nrhs = 1;
  id.lrhs = id.n;
  id.job = 3;
  dmumps_c(&id);
  return id.infog[0];
}

// The pattern analysed: slack rows found and eliminated unless switched off or absent.
int analyse(Pattern& p, const Settings& s) {
  if (s.eliminate_slacks) {
    p.slacks = std::make_unique<SlackElimination>(p.n, p.irn.data(), p.jcn.data(), p.irn.size());
    if (p.slacks->eliminated() == 0) p.slacks.reset();
  }
  const int n = p.slacks ? p.slacks->reduced_n() : p.n;
  p.reduced.irn = p.slacks ? p.slacks->reduced_irn() : p.irn;
  p.reduced.jcn = p.slacks ? p.slacks->reduced_jcn() : p.jcn;
  if (p.slacks) p.reduced_rhs.assign(static_cast<std::size_t>(n), 0.0);
  if (s.frontal) {
    p.frontal = std::make_unique<FrontalLdlt>(n, p.reduced.irn.data(), p.reduced.jcn.data(),
                                              p.reduced.irn.size());
    p.reduced.values.assign(p.reduced.irn.size(), 0.0);
    return 0;
  }
  return p.reduced.analyse(n, s);
}

// MA27's INFO(1) codes Ipopt's Ma27TSolverInterface acts on: 0 success, -5 singular; any other
// negative code is fatal (-3/-4 would ask for more workspace, which MUMPS manages itself).
constexpr ipfint kSingular = -5;
constexpr ipfint kFatal = -1;

extern "C" void ma27id(ipfint* icntl, double* cntl) {
  std::fill(icntl, icntl + 30, 0);
  std::fill(cntl, cntl + 5, 0.0);
  cntl[0] = 1e-6;  // pivot tolerance; Ipopt overwrites it with ma27_pivtol
}

// Analysis: N, NZ, IRN, ICN in; IKEEP receives our handle. INFO(5)/INFO(6) tell Ipopt how much
// of A and IW to allocate: A only the values (MUMPS keeps the factors), IW two words.
extern "C" void ma27ad(ipfint* n, ipfint* nz, const ipfint* irn, const ipfint* icn, ipfint* /*iw*/,
                       ipfint* /*liw*/, ipfint* ikeep, ipfint* /*iw1*/, ipfint* nsteps,
                       ipfint* /*iflag*/, ipfint* /*icntl*/, double* /*cntl*/, ipfint* info,
                       double* ops) {
  Cache& c = cache();
  std::fill(info, info + 20, 0);
  *ops = 0.0;
  *nsteps = 1;
  const std::uint64_t hash = pattern_hash(*n, *nz, irn, icn);
  auto it = std::find_if(c.patterns.begin(), c.patterns.end(), [&](const auto& p) {
    return same_pattern(*p, hash, c.settings, *n, *nz, irn, icn);
  });
  if (it != c.patterns.end()) {
    c.patterns.splice(c.patterns.begin(), c.patterns, it);  // most recently used
    ++c.counters.reused_analyses;
  } else {
    auto p = std::make_unique<Pattern>();
    p->hash = hash;
    p->pivot_order = c.settings.pivot_order;
    p->eliminate_slacks = c.settings.eliminate_slacks;
    p->n = *n;
    p->irn.assign(irn, irn + *nz);
    p->jcn.assign(icn, icn + *nz);
    p->handle = c.next_handle++;
    if (const int error = analyse(*p, c.settings); error < 0) {
      info[0] = kFatal;
      info[1] = error;
      return;
    }
    ++c.counters.analyses;
    c.patterns.push_front(std::move(p));
    while (c.patterns.size() > std::max<std::size_t>(1, c.settings.cached_patterns))
      c.patterns.pop_back();
  }
  ikeep[0] = c.patterns.front()->handle;
  ikeep[1] = kMagic;
  info[4] = 1;  // NRLNEC: Ipopt allocates max(NZ, factor x this) reals for A
  info[5] = 2;  // NIRNEC: IW holds our handle
}

// The reduced system's factorisation, or the full one's when the values admit neither slack
// pivot (analysed then, once per pattern; not seen on the lap NLP). Returns INFOG(1).
int factorise(Pattern& p, const double* a, double pivot_tolerance) {
  p.last_full = false;
  bool reduced = true;
  if (!p.slacks) {
    std::copy(a, a + p.irn.size(), p.reduced.values.begin());
  } else if (p.slacks->reduce(a, p.reduced.values)) {
    ++cache().counters.reduced_factorizations;
  } else {
    reduced = false;
  }
  if (reduced && p.frontal) {
    ++cache().counters.frontal_factorizations;
    return p.frontal->factorise(p.reduced.values.data(), pivot_tolerance) ==
                   FrontalLdlt::Status::kOk
               ? 0
               : -10;  // MUMPS's "numerically singular", which ma27bd maps to MA27's
  }
  if (reduced) return p.reduced.factorise(pivot_tolerance);
  p.last_full = true;
  if (!p.full) {
    p.full = std::make_unique<Mumps>();
    p.full->irn = p.irn;
    p.full->jcn = p.jcn;
    if (const int error = p.full->analyse(p.n, cache().settings); error < 0) {
      p.full.reset();
      return error;
    }
  }
  std::copy(a, a + p.irn.size(), p.full->values.begin());
  return p.full->factorise(pivot_tolerance);
}

// Numerical factorisation of the values in A[0..NZ); INFO(15) is the number of negative
// eigenvalues (the frontal LDLᵀ's count or MUMPS's INFOG(12) on the reduced system, which the
// slack elimination leaves equal to the full system's). IW receives the handle for the solves.
extern "C" void ma27bd(ipfint* /*n*/, ipfint* nz, const ipfint* /*irn*/, const ipfint* /*icn*/,
                       double* a, ipfint* /*la*/, ipfint* iw, ipfint* liw, ipfint* ikeep,
                       ipfint* /*nsteps*/, ipfint* maxfrt, ipfint* /*iw1*/, ipfint* /*icntl*/,
                       double* cntl, ipfint* info) {
  std::fill(info, info + 20, 0);
  *maxfrt = 1;
  Pattern* p = ikeep[1] == kMagic ? find_handle(ikeep[0]) : nullptr;
  if (p == nullptr || *liw < 2 || p->irn.size() != static_cast<std::size_t>(*nz)) {
    info[0] = kFatal;  // the analysis was dropped from the cache: cannot happen in one solve
    return;
  }
  const int error = factorise(*p, a, cntl[0]);
  ++cache().counters.factorizations;
  iw[0] = p->handle;
  iw[1] = kMagic;
  if (error == -10) {  // numerically singular
    info[0] = kSingular;
    return;
  }
  if (error < 0) {
    info[0] = kFatal;
    info[1] = error;
    return;
  }
  info[14] = p->last_full ? p->full->negative_pivots()
             : p->frontal ? p->frontal->negative_eigenvalues()
                          : p->reduced.negative_pivots();
}

// Solve with the factors of the last factorisation, RHS overwritten by the solution.
extern "C" void ma27cd(ipfint* n, double* /*a*/, ipfint* /*la*/, ipfint* iw, ipfint* liw,
                       double* /*w*/, ipfint* /*maxfrt*/, double* rhs, ipfint* /*iw1*/,
                       ipfint* /*nsteps*/, ipfint* /*icntl*/, double* /*cntl*/) {
  Pattern* p = (*liw >= 2 && iw[1] == kMagic) ? find_handle(iw[0]) : nullptr;
  if (p == nullptr || p->n != *n) {
    // MA27CD has no error return: a NaN solution makes Ipopt reject the step and stop with an
    // error status rather than continue on a wrong one.
    std::fill(rhs, rhs + *n, std::numeric_limits<double>::quiet_NaN());
    return;
  }
  int error = 0;
  auto solve_reduced = [&](double* b) {
    if (!p->frontal) return p->reduced.solve(b);
    p->frontal->solve(b);
    return 0;
  };
  if (p->last_full) {
    error = p->full->solve(rhs);
  } else if (!p->slacks) {
    error = solve_reduced(rhs);
  } else {
    p->slacks->reduce_rhs(rhs, p->reduced_rhs.data());
    error = solve_reduced(p->reduced_rhs.data());
    if (error >= 0) p->slacks->recover(p->reduced_rhs.data(), rhs);
  }
  ++cache().counters.solves;
  if (error < 0) std::fill(rhs, rhs + *n, std::numeric_limits<double>::quiet_NaN());
}

}  // namespace

void select(Ipopt::OptionsList& options, const Settings& settings) {
  static const bool installed = [] {
    LSL_setMA27(&ma27ad, &ma27bd, &ma27cd, &ma27id);
    return true;
  }();
  (void)installed;
  cache().settings = settings;
  options.SetStringValue("linear_solver", "ma27");
  options.SetStringValue("linear_system_scaling", "none");  // MC19 is HSL's, not loaded
  // MUMPS's pivot tolerances as Ipopt's MUMPS interface sets them (mumps_pivtol/_pivtolmax).
  options.SetNumericValue("ma27_pivtol", 1e-6);
  options.SetNumericValue("ma27_pivtolmax", 0.1);
}

Counters counters() {
  return cache().counters;
}

void clear() {
  cache().patterns.clear();
}

}  // namespace pitwall::engine::cached_mumps
