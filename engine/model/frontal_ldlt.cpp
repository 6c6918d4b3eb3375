#include "engine/model/frontal_ldlt.hpp"

#include <algorithm>
#include <cmath>

extern "C" {
// LAPACK's Bunch-Kaufman factorisation and solve (the hidden lengths of gfortran's CHARACTER
// arguments last).
void dsytrf_(const char* uplo, const int* n, double* a, const int* lda, int* ipiv, double* work,
             const int* lwork, int* info, std::size_t uplo_length);
void dsytrs_(const char* uplo, const int* n, const int* nrhs, const double* a, const int* lda,
             const int* ipiv, double* b, const int* ldb, int* info, std::size_t uplo_length);
}

namespace pitwall::engine {
namespace {

std::size_t at(int i) {
  return static_cast<std::size_t>(i);
}

// Rows with more neighbours than this are dense (the lap sums: fuel, energy limits; a run of
// laps' per-lap limits): inside the band order they would widen it for every row they touch.
// A band row has a few dozen neighbours at most; a fixed bound, not one growing with n, so
// that a lap's sums stay dense in a run of many laps.
constexpr int kDenseDegree = 64;

// Breadth-first levels from `start` among the vertices with `in_play`; returns the visit order.
std::vector<int> breadth_first(int start, const std::vector<std::vector<int>>& adjacent,
                               const std::vector<char>& in_play, std::vector<char>& seen,
                               const std::vector<int>& degree) {
  std::vector<int> order{start};
  seen[at(start)] = 1;
  std::vector<int> next;
  for (std::size_t head = 0; head < order.size(); ++head) {
    next.clear();
    for (int w : adjacent[at(order[head])])
      if (in_play[at(w)] && !seen[at(w)]) {
        seen[at(w)] = 1;
        next.push_back(w);
      }
    std::sort(next.begin(), next.end(), [&](int a, int b) {
      return degree[at(a)] != degree[at(b)] ? degree[at(a)] < degree[at(b)] : a < b;
    });
    order.insert(order.end(), next.begin(), next.end());
  }
  return order;
}

}  // namespace

FrontalLdlt::FrontalLdlt(int n, const int* irn, const int* jcn, std::size_t nnz)
    : n_(n),
      new_of_old_(at(n)),
      old_of_new_(at(n)),
      var_slot_(at(n), -1),
      summed_(at(n), 0),
      rhs_new_(at(n)) {
  std::vector<std::vector<int>> adjacent(at(n));
  for (std::size_t k = 0; k < nnz; ++k) {
    const int r = irn[k] - 1, c = jcn[k] - 1;
    if (r == c) continue;
    adjacent[at(r)].push_back(c);
    adjacent[at(c)].push_back(r);
  }
  for (auto& a : adjacent) {
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
  }
  order(adjacent);

  // Row k's entries with column >= k (new order), as a compressed row structure.
  row_start_.assign(at(n) + 1, 0);
  for (std::size_t k = 0; k < nnz; ++k)
    ++row_start_[at(std::min(new_of_old_[at(irn[k] - 1)], new_of_old_[at(jcn[k] - 1)])) + 1];
  for (int k = 0; k < n; ++k) row_start_[at(k) + 1] += row_start_[at(k)];
  entry_col_.resize(nnz);
  entry_triplet_.resize(nnz);
  std::vector<int> fill(row_start_.begin(), row_start_.end() - 1);
  for (std::size_t k = 0; k < nnz; ++k) {
    const int a = new_of_old_[at(irn[k] - 1)], b = new_of_old_[at(jcn[k] - 1)];
    const int e = fill[at(std::min(a, b))]++;
    entry_col_[at(e)] = std::max(a, b);
    entry_triplet_[at(e)] = static_cast<int>(k);
    if (!dense_[at(irn[k] - 1)] && !dense_[at(jcn[k] - 1)])
      bandwidth_ = std::max(bandwidth_, std::abs(a - b));
  }
  capacity_ = 64;
  front_.assign(capacity_ * capacity_, 0.0);
  slot_var_.assign(capacity_, -1);
}

// Reverse Cuthill-McKee from a pseudo-peripheral vertex of each component, each dense row after
// its last neighbour.
void FrontalLdlt::order(const std::vector<std::vector<int>>& adjacent) {
  const int limit = kDenseDegree;
  std::vector<char> in_play(at(n_), 1);
  for (int v = 0; v < n_; ++v)
    if (static_cast<int>(adjacent[at(v)].size()) > limit) in_play[at(v)] = 0;
  std::vector<int> degree(at(n_), 0);
  for (int v = 0; v < n_; ++v)
    for (int w : adjacent[at(v)]) degree[at(v)] += in_play[at(w)];

  // A vertex whose only neighbours are dense rows (the slack of a dense inequality row) goes
  // with its row: in a component of its own it would come first and bring the row into the
  // front from the start.
  std::vector<std::vector<int>> attached(at(n_));
  std::vector<char> placed(at(n_), 0);
  for (int v = 0; v < n_; ++v) {
    if (!in_play[at(v)] || degree[at(v)] > 0 || adjacent[at(v)].empty()) continue;
    attached[at(adjacent[at(v)].front())].push_back(v);
    placed[at(v)] = 1;
  }
  std::vector<int> sequence;
  sequence.reserve(at(n_));
  for (int v0 = 0; v0 < n_; ++v0) {
    if (!in_play[at(v0)] || placed[at(v0)]) continue;
    // Pseudo-peripheral start: twice, the lowest-degree vertex of the last level.
    int start = v0;
    for (int sweep = 0; sweep < 2; ++sweep) {
      std::vector<char> seen = placed;
      const std::vector<int> visit = breadth_first(start, adjacent, in_play, seen, degree);
      start = visit.back();
      for (auto it = visit.rbegin(); it != visit.rend(); ++it)
        if (degree[at(*it)] < degree[at(start)]) start = *it;
    }
    const std::vector<int> visit = breadth_first(start, adjacent, in_play, placed, degree);
    sequence.insert(sequence.end(), visit.begin(), visit.end());
  }
  std::reverse(sequence.begin(), sequence.end());
  // Each dense row right after its last neighbour in the band: from there it is fully summed
  // and leaves the front, which a row kept to the end would widen from its first neighbour on.
  // A run of laps has a row per lap for each per-lap energy limit: at the end they would make
  // the front grow by two rows a lap; here each leaves with its lap. The sums over the whole
  // problem (a lap's, or a race's fuel) have their last neighbour at the band's end either way.
  std::vector<int> position(at(n_), -1);
  for (std::size_t k = 0; k < sequence.size(); ++k) position[at(sequence[k])] = static_cast<int>(k);
  std::vector<std::vector<int>> after(sequence.size() + 1);
  for (int v = 0; v < n_; ++v) {
    if (in_play[at(v)]) continue;
    int last = -1;
    for (int w : adjacent[at(v)])
      if (in_play[at(w)]) last = std::max(last, position[at(w)]);
    after[last < 0 ? sequence.size() : at(last)].push_back(v);
    ++dense_rows_;
  }
  std::vector<int> placed_order;
  placed_order.reserve(at(n_));
  for (std::size_t k = 0; k <= sequence.size(); ++k) {
    if (k < sequence.size()) placed_order.push_back(sequence[k]);
    for (int d : after[k]) {
      placed_order.insert(placed_order.end(), attached[at(d)].begin(), attached[at(d)].end());
      placed_order.push_back(d);
    }
  }
  for (int k = 0; k < n_; ++k) {
    old_of_new_[at(k)] = placed_order[at(k)];
    new_of_old_[at(placed_order[at(k)])] = k;
  }
  dense_.assign(at(n_), 0);
  for (int v = 0; v < n_; ++v) dense_[at(v)] = in_play[at(v)] ? 0 : 1;
}

void FrontalLdlt::grow_front() {
  const std::size_t bigger = 2 * capacity_;
  std::vector<double> larger(bigger * bigger, 0.0);
  for (int c = 0; c < size_; ++c)
    for (int r = 0; r < size_; ++r) larger[at(c) * bigger + at(r)] = f(r, c);
  front_.swap(larger);
  capacity_ = bigger;
  slot_var_.resize(capacity_, -1);
}

int FrontalLdlt::add_to_front(int var) {
  if (at(size_) == capacity_) grow_front();
  const int slot = size_++;
  for (int s = 0; s < size_; ++s) f(s, slot) = f(slot, s) = 0.0;
  slot_var_[at(slot)] = var;
  var_slot_[at(var)] = slot;
  largest_front_ = std::max(largest_front_, size_);
  return slot;
}

// Moves the last slot into `slot` (the front stays contiguous).
void FrontalLdlt::remove_from_front(int slot) {
  const int last = size_ - 1;
  var_slot_[at(slot_var_[at(slot)])] = -1;
  if (slot != last) {
    for (int s = 0; s < size_; ++s) f(s, slot) = f(s, last);
    for (int t = 0; t < size_; ++t) f(slot, t) = f(last, t);
    slot_var_[at(slot)] = slot_var_[at(last)];
    var_slot_[at(slot_var_[at(slot)])] = slot;
  }
  --size_;
}

double FrontalLdlt::column_max(int slot, int skip) const {
  double m = 0.0;
  const double* col = &front_[at(slot) * capacity_];
  for (int s = 0; s < size_; ++s)
    if (s != slot && s != skip) m = std::max(m, std::abs(col[s]));
  return m;
}

void FrontalLdlt::eliminate_1x1(int p) {
  const double d = f(p, p);
  Pivot pv{.a = slot_var_[at(p)], .d00 = 1.0 / d};
  pv.begin = static_cast<int>(col_var_.size());
  pv.value_begin = static_cast<int>(col_value_.size());
  double* cp = &front_[at(p) * capacity_];
  for (int s = 0; s < size_; ++s) {
    if (s == p || cp[s] == 0.0) continue;
    col_var_.push_back(slot_var_[at(s)]);
    col_value_.push_back(cp[s] * pv.d00);
  }
  pv.end = static_cast<int>(col_var_.size());
  // Schur complement: F ← F − l (d l)ᵀ over the front without p. With F_pp set to 0 the inner
  // loop runs over the whole column without a branch (row p is dropped afterwards anyway).
  cp[p] = 0.0;
  for (int q = 0; q < size_; ++q) {
    const double w = cp[q];
    if (w == 0.0) continue;
    double* cq = &front_[at(q) * capacity_];
    const double scale = w * pv.d00;
    for (int s = 0; s < size_; ++s) cq[s] -= cp[s] * scale;
  }
  if (d < 0.0) ++negative_;
  pivots_.push_back(pv);
  remove_from_front(p);
}

void FrontalLdlt::eliminate_2x2(int p, int q) {
  const double a = f(p, p), b = f(q, p), e = f(q, q);
  const double det = a * e - b * b;
  Pivot pv{.a = slot_var_[at(p)],
           .b = slot_var_[at(q)],
           .d00 = e / det,
           .d01 = -b / det,
           .d11 = a / det};
  pv.begin = static_cast<int>(col_var_.size());
  pv.value_begin = static_cast<int>(col_value_.size());
  double* cp = &front_[at(p) * capacity_];
  double* cq = &front_[at(q) * capacity_];
  for (int s = 0; s < size_; ++s) {
    if (s == p || s == q || (cp[s] == 0.0 && cq[s] == 0.0)) continue;
    col_var_.push_back(slot_var_[at(s)]);
    col_value_.push_back(cp[s] * pv.d00 + cq[s] * pv.d01);  // [F_sp F_sq] D⁻¹
    col_value_.push_back(cp[s] * pv.d01 + cq[s] * pv.d11);
  }
  pv.end = static_cast<int>(col_var_.size());
  // As for a 1×1 pivot: rows p and q zeroed so that the update needs no branch.
  cp[p] = cp[q] = cq[p] = cq[q] = 0.0;
  for (int t = 0; t < size_; ++t) {
    if (cp[t] == 0.0 && cq[t] == 0.0) continue;
    double* ct = &front_[at(t) * capacity_];
    const double wp = cp[t] * pv.d00 + cq[t] * pv.d01;
    const double wq = cp[t] * pv.d01 + cq[t] * pv.d11;
    for (int s = 0; s < size_; ++s) ct[s] -= cp[s] * wp + cq[s] * wq;
  }
  // One eigenvalue of each sign if det < 0, else both of the sign of the diagonal.
  negative_ += det < 0.0 ? 1 : (a < 0.0 ? 2 : 0);
  pivots_.push_back(pv);
  remove_from_front(std::max(p, q));
  remove_from_front(std::min(p, q));
}

// The 1×1 test, else the 2×2 test with the largest off-diagonal if that variable is fully summed
// too (MA57's: the growth |D⁻¹| times the columns' other entries at most 1/u).
FrontalLdlt::Outcome FrontalLdlt::try_pivot(int slot, double u) {
  const double* col = &front_[at(slot) * capacity_];
  int partner = -1;
  double largest = 0.0;
  for (int s = 0; s < size_; ++s)
    if (s != slot && std::abs(col[s]) > largest) {
      largest = std::abs(col[s]);
      partner = s;
    }
  const double a = col[slot];
  if (a == 0.0 && largest == 0.0) return Outcome::kZeroColumn;  // updates cannot change it
  if (a != 0.0 && std::abs(a) >= u * largest) {
    eliminate_1x1(slot);
    return Outcome::kEliminated;
  }
  if (partner < 0 || !summed_[at(slot_var_[at(partner)])]) return Outcome::kDelayed;
  const double b = col[partner], e = f(partner, partner);
  const double det = a * e - b * b;
  if (det == 0.0) return Outcome::kDelayed;
  const double cp = column_max(slot, partner), cq = column_max(partner, slot);
  const double limit = std::abs(det) / u;
  if (std::abs(e) * cp + std::abs(b) * cq > limit || std::abs(b) * cp + std::abs(a) * cq > limit)
    return Outcome::kDelayed;
  eliminate_2x2(slot, partner);
  return Outcome::kEliminated;
}

FrontalLdlt::Status FrontalLdlt::factorise_final_block() {
  const int m = size_;
  final_vars_.assign(slot_var_.begin(), slot_var_.begin() + m);
  final_factor_.resize(at(m) * at(m));
  for (int c = 0; c < m; ++c)
    for (int r = 0; r < m; ++r) final_factor_[at(c) * at(m) + at(r)] = f(r, c);
  final_ipiv_.resize(at(m));
  work_.resize(std::max<std::size_t>(1, at(m) * 64));
  const int lwork = static_cast<int>(work_.size());
  int info = 0;
  dsytrf_("L", &m, final_factor_.data(), &m, final_ipiv_.data(), work_.data(), &lwork, &info, 1);
  while (size_ > 0) remove_from_front(size_ - 1);
  if (info != 0) return Status::kSingular;
  for (int i = 0; i < m;) {
    const double d = final_factor_[at(i) * at(m) + at(i)];
    if (final_ipiv_[at(i)] > 0) {  // 1×1 block
      negative_ += d < 0.0;
      i += 1;
      continue;
    }
    const double off = final_factor_[at(i) * at(m) + at(i) + 1];
    const double e = final_factor_[at(i + 1) * at(m) + at(i) + 1];
    const double det = d * e - off * off;
    negative_ += det < 0.0 ? 1 : (d < 0.0 ? 2 : 0);
    i += 2;
  }
  return Status::kOk;
}

FrontalLdlt::Status FrontalLdlt::factorise(const double* values, double pivot_tolerance) {
  const double u = std::clamp(pivot_tolerance, 1e-12, 1.0);
  while (size_ > 0) remove_from_front(size_ - 1);
  std::fill(summed_.begin(), summed_.end(), 0);
  pivots_.clear();
  col_var_.clear();
  col_value_.clear();
  final_vars_.clear();
  negative_ = largest_front_ = delayed_ = 0;
  std::vector<int>& candidates = candidates_;
  candidates.clear();
  for (int k = 0; k < n_; ++k) {
    if (var_slot_[at(k)] < 0) add_to_front(k);
    for (int e = row_start_[at(k)]; e < row_start_[at(k) + 1]; ++e) {
      const int col = entry_col_[at(e)];
      if (var_slot_[at(col)] < 0) add_to_front(col);
      const int sk = var_slot_[at(k)], sc = var_slot_[at(col)];
      const double v = values[entry_triplet_[at(e)]];
      f(sk, sc) += v;
      if (sc != sk) f(sc, sk) += v;
    }
    summed_[at(k)] = 1;
    candidates.push_back(k);
    bool progress = true;
    while (progress && !candidates.empty()) {
      progress = false;
      for (std::size_t i = 0; i < candidates.size(); ++i) {
        const Outcome outcome = try_pivot(var_slot_[at(candidates[i])], u);
        if (outcome == Outcome::kZeroColumn) return Status::kSingular;
        if (outcome == Outcome::kDelayed) continue;
        // Drop what was eliminated (one variable, or two for a 2×2 pivot).
        candidates.erase(std::remove_if(candidates.begin(), candidates.end(),
                                        [&](int v) { return var_slot_[at(v)] < 0; }),
                         candidates.end());
        progress = true;
        break;
      }
    }
    if (var_slot_[at(k)] >= 0) ++delayed_;
  }
  return size_ > 0 ? factorise_final_block() : Status::kOk;
}

void FrontalLdlt::solve(double* rhs) {
  double* x = rhs_new_.data();
  for (int k = 0; k < n_; ++k) x[k] = rhs[old_of_new_[at(k)]];
  for (const Pivot& pv : pivots_) {  // forward: z = L⁻¹ b
    const double za = x[pv.a];
    if (pv.b < 0) {
      for (int e = pv.begin; e < pv.end; ++e)
        x[col_var_[at(e)]] -= col_value_[at(pv.value_begin + e - pv.begin)] * za;
      continue;
    }
    const double zb = x[pv.b];
    for (int e = pv.begin; e < pv.end; ++e) {
      const std::size_t v = at(pv.value_begin + 2 * (e - pv.begin));
      x[col_var_[at(e)]] -= col_value_[v] * za + col_value_[v + 1] * zb;
    }
  }
  if (!final_vars_.empty()) {  // the last block, solved whole
    const int m = static_cast<int>(final_vars_.size()), one = 1;
    work_.resize(std::max(work_.size(), at(m)));
    for (int i = 0; i < m; ++i) work_[at(i)] = x[final_vars_[at(i)]];
    int info = 0;
    dsytrs_("L", &m, &one, final_factor_.data(), &m, final_ipiv_.data(), work_.data(), &m, &info,
            1);
    for (int i = 0; i < m; ++i) x[final_vars_[at(i)]] = work_[at(i)];
  }
  for (auto it = pivots_.rbegin(); it != pivots_.rend(); ++it) {  // D⁻¹, then L⁻ᵀ
    const Pivot& pv = *it;
    if (pv.b < 0) {
      double xa = pv.d00 * x[pv.a];
      for (int e = pv.begin; e < pv.end; ++e)
        xa -= col_value_[at(pv.value_begin + e - pv.begin)] * x[col_var_[at(e)]];
      x[pv.a] = xa;
      continue;
    }
    double xa = pv.d00 * x[pv.a] + pv.d01 * x[pv.b];
    double xb = pv.d01 * x[pv.a] + pv.d11 * x[pv.b];
    for (int e = pv.begin; e < pv.end; ++e) {
      const std::size_t v = at(pv.value_begin + 2 * (e - pv.begin));
      xa -= col_value_[v] * x[col_var_[at(e)]];
      xb -= col_value_[v + 1] * x[col_var_[at(e)]];
    }
    x[pv.a] = xa;
    x[pv.b] = xb;
  }
  for (int k = 0; k < n_; ++k) rhs[old_of_new_[at(k)]] = x[k];
}

}  // namespace pitwall::engine
