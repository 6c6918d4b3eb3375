#include "engine/model/cached_mumps.hpp"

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

// One analysed pattern and its MUMPS instance (which keeps the factors between "factorise" and
// "solve"). MUMPS keeps pointers to the pattern and values, so they live here.
struct Pattern {
  std::uint64_t hash = 0;
  int pivot_order = 7;
  std::vector<MUMPS_INT> irn, jcn;
  std::vector<double> values;
  DMUMPS_STRUC_C id{};
  ipfint handle = 0;
  bool alive = false;

  Pattern() = default;
  Pattern(const Pattern&) = delete;
  Pattern& operator=(const Pattern&) = delete;
  ~Pattern() {
    if (!alive) return;
    id.job = -2;
    dmumps_c(&id);
  }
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

bool same_pattern(const Pattern& p, std::uint64_t hash, int pivot_order, ipfint n, ipfint nz,
                  const ipfint* irn, const ipfint* jcn) {
  return p.hash == hash && p.pivot_order == pivot_order && p.id.n == n &&
         p.irn.size() == static_cast<std::size_t>(nz) && std::equal(irn, irn + nz, p.irn.begin()) &&
         std::equal(jcn, jcn + nz, p.jcn.begin());
}

Pattern* find_handle(ipfint handle) {
  for (auto& p : cache().patterns)
    if (p->handle == handle) return p.get();
  return nullptr;
}

// A new MUMPS instance for the pattern, ordered and analysed (JOB = 1). The controls are those
// of Ipopt 3.11's MumpsSolverInterface with the lap solver's options (docs/lap-solver.md).
// Returns MUMPS's INFOG(1) (0 on success).
int analyse(Pattern& p, ipfint n, const Settings& s) {
  p.id.sym = 2;  // general symmetric (indefinite)
  p.id.par = 1;
  p.id.job = -1;
  p.id.comm_fortran = kUseCommWorld;
  dmumps_c(&p.id);
  p.alive = true;
  p.id.icntl[0] = p.id.icntl[1] = p.id.icntl[2] = p.id.icntl[3] = 0;  // silent
  p.id.icntl[5] = 0;  // ICNTL(6): no permutation to a zero-free diagonal (no values yet)
  p.id.icntl[6] = s.pivot_order;
  p.id.icntl[7] = 0;   // ICNTL(8): no scaling (the NLP is scaled by construction)
  p.id.icntl[9] = 0;   // ICNTL(10): no iterative refinement (Ipopt refines itself)
  p.id.icntl[12] = 1;  // ICNTL(13): root factorised sequentially, so INFOG(12) is the inertia
  p.id.icntl[13] = s.mem_percent;
  p.id.n = n;
  p.id.nnz = static_cast<MUMPS_INT8>(p.irn.size());
  p.id.irn = p.irn.data();
  p.id.jcn = p.jcn.data();
  p.values.assign(p.irn.size(), 0.0);
  p.id.a = p.values.data();
  p.id.job = 1;
  dmumps_c(&p.id);
  return p.id.infog[0];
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
  const int order = c.settings.pivot_order;
  auto it = std::find_if(c.patterns.begin(), c.patterns.end(), [&](const auto& p) {
    return same_pattern(*p, hash, order, *n, *nz, irn, icn);
  });
  if (it != c.patterns.end()) {
    c.patterns.splice(c.patterns.begin(), c.patterns, it);  // most recently used
    ++c.counters.reused_analyses;
  } else {
    auto p = std::make_unique<Pattern>();
    p->hash = hash;
    p->pivot_order = order;
    p->irn.assign(irn, irn + *nz);
    p->jcn.assign(icn, icn + *nz);
    p->handle = c.next_handle++;
    if (analyse(*p, *n, c.settings) < 0) {
      info[0] = kFatal;
      info[1] = p->id.infog[0];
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

// Numerical factorisation of the values in A[0..NZ); INFO(15) is the number of negative
// eigenvalues (MUMPS's INFOG(12)). IW receives the handle for the solves.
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
  std::copy(a, a + *nz, p->values.begin());
  p->id.cntl[0] = cntl[0];  // Ipopt's current pivot tolerance (raised on bad solves)
  p->id.job = 2;
  dmumps_c(&p->id);
  for (int attempt = 0; attempt < 20 && (p->id.infog[0] == -8 || p->id.infog[0] == -9); ++attempt) {
    p->id.icntl[13] *= 2;  // more working memory, as Ipopt's MUMPS interface does
    dmumps_c(&p->id);
  }
  ++cache().counters.factorizations;
  iw[0] = p->handle;
  iw[1] = kMagic;
  const int error = p->id.infog[0];
  if (error == -10) {  // numerically singular
    info[0] = kSingular;
    return;
  }
  if (error < 0) {
    info[0] = kFatal;
    info[1] = error;
    return;
  }
  info[14] = p->id.infog[11];
}

// Solve with the factors of the last factorisation, RHS overwritten by the solution.
extern "C" void ma27cd(ipfint* n, double* /*a*/, ipfint* /*la*/, ipfint* iw, ipfint* liw,
                       double* /*w*/, ipfint* /*maxfrt*/, double* rhs, ipfint* /*iw1*/,
                       ipfint* /*nsteps*/, ipfint* /*icntl*/, double* /*cntl*/) {
  Pattern* p = (*liw >= 2 && iw[1] == kMagic) ? find_handle(iw[0]) : nullptr;
  if (p == nullptr || p->id.n != *n) {
    // MA27CD has no error return: a NaN solution makes Ipopt reject the step and stop with an
    // error status rather than continue on a wrong one.
    std::fill(rhs, rhs + *n, std::numeric_limits<double>::quiet_NaN());
    return;
  }
  p->id.rhs = rhs;
  p->id.nrhs = 1;
  p->id.lrhs = *n;
  p->id.job = 3;
  dmumps_c(&p->id);
  ++cache().counters.solves;
  if (p->id.infog[0] < 0) std::fill(rhs, rhs + *n, std::numeric_limits<double>::quiet_NaN());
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
