#include "engine/model/slack_elimination.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace pitwall::engine {
namespace {

constexpr int kNone = -2;     // no off-diagonal entry seen yet
constexpr int kSeveral = -1;  // off-diagonal entries to more than one other row

std::size_t at(int i) {
  return static_cast<std::size_t>(i);
}

std::uint64_t pair_key(int a, int b) {
  return (static_cast<std::uint64_t>(std::max(a, b)) << 32) |
         static_cast<std::uint32_t>(std::min(a, b));
}

}  // namespace

SlackElimination::SlackElimination(int n, const int* irn, const int* jcn, std::size_t nnz)
    : n_(n), reduced_index_(at(n), -1), kind_(nnz, Kind::kKept), destination_(nnz, -1) {
  std::vector<int> neighbour(at(n), kNone);
  std::vector<char> has_diagonal(at(n), 0);
  std::vector<std::vector<int>> adjacent(at(n));
  auto note = [&](int row, int other) {
    int& nb = neighbour[at(row)];
    nb = nb == kNone || nb == other ? other : kSeveral;
    adjacent[at(row)].push_back(other);
  };
  for (std::size_t k = 0; k < nnz; ++k) {
    const int r = irn[k] - 1, c = jcn[k] - 1;
    if (r == c) {
      has_diagonal[at(r)] = 1;
    } else {
      note(r, c);
      note(c, r);
    }
  }
  for (auto& a : adjacent) {
    std::sort(a.begin(), a.end());
    a.erase(std::unique(a.begin(), a.end()), a.end());
  }
  auto leaf = [&](int row) { return has_diagonal[at(row)] && neighbour[at(row)] >= 0; };

  // Slacks: leaves whose neighbour t is not a leaf (an isolated pair is left to MUMPS), is
  // the neighbour of no other leaf, and has few enough other neighbours.
  std::vector<int> leaves_at(at(n), 0);
  for (int s = 0; s < n; ++s)
    if (leaf(s) && !leaf(neighbour[at(s)])) ++leaves_at[at(neighbour[at(s)])];
  std::vector<int> slack_of_row(at(n), -1), slack_at_t(at(n), -1);
  for (int s = 0; s < n; ++s) {
    if (!leaf(s)) continue;
    const int t = neighbour[at(s)];
    if (leaf(t) || leaves_at[at(t)] != 1 ||
        static_cast<int>(adjacent[at(t)].size()) - 1 > kMaxCondensedDegree)
      continue;
    slack_of_row[at(s)] = slack_at_t[at(t)] = static_cast<int>(slacks_.size());
    slacks_.push_back({.s = s, .t = t});
  }
  for (int q = 0; q < n; ++q)
    if (slack_of_row[at(q)] < 0) reduced_index_[at(q)] = reduced_n_++;

  // The kept triplets, renumbered; the couplings of each t with its partners.
  std::unordered_map<std::uint64_t, int> slot_of_pair;
  auto add_triplet = [&](int r, int c) {
    const int slot = static_cast<int>(reduced_irn_.size());
    reduced_irn_.push_back(r + 1);
    reduced_jcn_.push_back(c + 1);
    slot_of_pair.emplace(pair_key(r, c), slot);
    return slot;
  };
  std::vector<std::vector<std::pair<int, int>>> t_couplings(slacks_.size());  // (triplet, row)
  for (std::size_t k = 0; k < nnz; ++k) {
    const int r = irn[k] - 1, c = jcn[k] - 1;
    const int slack = slack_of_row[at(r)] >= 0 ? slack_of_row[at(r)] : slack_of_row[at(c)];
    if (slack >= 0) {
      kind_[k] = r == c ? Kind::kSlackDiagonal : Kind::kSlackCoupling;
      destination_[k] = slack;
      continue;
    }
    const int rr = reduced_index_[at(r)], rc = reduced_index_[at(c)];
    const auto found = slot_of_pair.find(pair_key(rr, rc));
    destination_[k] = found != slot_of_pair.end() ? found->second : add_triplet(rr, rc);
    if (r == c) continue;
    if (slack_at_t[at(r)] >= 0)
      t_couplings[at(slack_at_t[at(r)])].emplace_back(static_cast<int>(k), c);
    if (slack_at_t[at(c)] >= 0)
      t_couplings[at(slack_at_t[at(c)])].emplace_back(static_cast<int>(k), r);
  }

  for (std::size_t j = 0; j < slacks_.size(); ++j) {
    Slack& sl = slacks_[j];
    const int rt = reduced_index_[at(sl.t)];
    const auto diagonal = slot_of_pair.find(pair_key(rt, rt));
    sl.t_diagonal = diagonal != slot_of_pair.end() ? diagonal->second : add_triplet(rt, rt);
    sl.partners_begin = static_cast<int>(partners_.size());
    for (int row : adjacent[at(sl.t)])
      if (row != sl.s) partners_.push_back(reduced_index_[at(row)]);
    sl.partners_end = static_cast<int>(partners_.size());
    sl.couplings_begin = static_cast<int>(couplings_.size());
    for (const auto& [triplet, row] : t_couplings[j]) {
      const auto first = partners_.begin() + sl.partners_begin;
      const auto last = partners_.begin() + sl.partners_end;
      const int partner = static_cast<int>(std::find(first, last, reduced_index_[at(row)]) - first);
      couplings_.push_back({.triplet = triplet, .partner = partner});
    }
    sl.couplings_end = static_cast<int>(couplings_.size());
    // J_tᵀJ_t, for the 2×2 pivot: one slot per unordered partner pair (a ≥ b).
    sl.pairs_begin = static_cast<int>(pair_slot_.size());
    for (int a = sl.partners_begin; a < sl.partners_end; ++a)
      for (int b = sl.partners_begin; b <= a; ++b) {
        const auto found = slot_of_pair.find(pair_key(partners_[at(a)], partners_[at(b)]));
        pair_slot_.push_back(found != slot_of_pair.end()
                                 ? found->second
                                 : add_triplet(partners_[at(a)], partners_[at(b)]));
      }
  }
  partner_value_.assign(partners_.size(), 0.0);
  slack_solution_.assign(2 * slacks_.size(), 0.0);
}

bool SlackElimination::reduce(const double* values, std::vector<double>& reduced) {
  reduced.resize(reduced_irn_.size());  // sized once: no allocation after the first call
  std::fill(reduced.begin(), reduced.end(), 0.0);
  for (Slack& sl : slacks_) sl.d = sl.b = 0.0;
  for (std::size_t k = 0; k < kind_.size(); ++k) {
    const std::size_t dest = at(destination_[k]);
    switch (kind_[k]) {
      case Kind::kKept:
        reduced[dest] += values[k];
        break;
      case Kind::kSlackDiagonal:
        slacks_[dest].d += values[k];
        break;
      case Kind::kSlackCoupling:
        slacks_[dest].b += values[k];
        break;
    }
  }
  std::fill(partner_value_.begin(), partner_value_.end(), 0.0);
  two_by_two_ = 0;
  for (Slack& sl : slacks_) {
    for (int k = sl.couplings_begin; k < sl.couplings_end; ++k) {
      const Coupling& cp = couplings_[at(k)];
      partner_value_[at(sl.partners_begin + cp.partner)] += values[cp.triplet];
    }
    const double d = sl.d, b = sl.b, c = reduced[at(sl.t_diagonal)];
    // d = 0 is a row with no bound and no curvature (the race NLP's epigraph variable of a
    // one-piece map, until Ipopt perturbs it): the 2×2 pivot [0 b; b c] is still indefinite.
    if (!std::isfinite(d) || !std::isfinite(b) || !std::isfinite(c) || !(d >= 0.0)) return false;
    sl.two_by_two = d < std::abs(b);
    if (!sl.two_by_two) {            // 1×1 pivot d: K_tt − b²/d
      if (!(d > 0.0)) return false;  // d = b = 0: a zero row, singular
      reduced[at(sl.t_diagonal)] = c - b * b / d;
      continue;
    }
    const double det = d * c - b * b;  // < 0 for c ≤ 0 (c = −δd): one eigenvalue of each sign
    if (!(det < 0.0)) return false;
    sl.m_ss = c / det;
    sl.m_st = -b / det;
    sl.m_tt = d / det;
    ++two_by_two_;
    reduced[at(sl.t_diagonal)] = -1.0;  // t decoupled: its negative eigenvalue stays counted
    for (int k = sl.couplings_begin; k < sl.couplings_end; ++k)
      reduced[at(destination_[at(couplings_[at(k)].triplet)])] = 0.0;
    int pair = sl.pairs_begin;
    for (int a = sl.partners_begin; a < sl.partners_end; ++a)
      for (int q = sl.partners_begin; q <= a; ++q)
        reduced[at(pair_slot_[at(pair++)])] -=
            sl.m_tt * partner_value_[at(a)] * partner_value_[at(q)];
  }
  return true;
}

void SlackElimination::reduce_rhs(const double* rhs, double* reduced) const {
  for (int q = 0; q < n_; ++q)
    if (const int rq = reduced_index_[at(q)]; rq >= 0) reduced[rq] = rhs[q];
  for (const Slack& sl : slacks_) {
    const int rt = reduced_index_[at(sl.t)];
    if (!sl.two_by_two) {
      reduced[rt] -= sl.b / sl.d * rhs[sl.s];
      continue;
    }
    const double z = sl.m_st * rhs[sl.s] + sl.m_tt * rhs[sl.t];  // (M⁻¹ r)_t
    for (int a = sl.partners_begin; a < sl.partners_end; ++a)
      reduced[partners_[at(a)]] -= partner_value_[at(a)] * z;
    reduced[rt] = 0.0;
  }
}

void SlackElimination::recover(const double* reduced_solution, double* rhs) {
  for (std::size_t j = 0; j < slacks_.size(); ++j) {
    const Slack& sl = slacks_[j];
    if (!sl.two_by_two) {
      slack_solution_[2 * j] =
          (rhs[sl.s] - sl.b * reduced_solution[reduced_index_[at(sl.t)]]) / sl.d;
      continue;
    }
    double w = rhs[sl.t];  // r_t − J_t x
    for (int a = sl.partners_begin; a < sl.partners_end; ++a)
      w -= partner_value_[at(a)] * reduced_solution[partners_[at(a)]];
    slack_solution_[2 * j] = sl.m_ss * rhs[sl.s] + sl.m_st * w;
    slack_solution_[2 * j + 1] = sl.m_st * rhs[sl.s] + sl.m_tt * w;
  }
  for (int q = 0; q < n_; ++q)
    if (const int rq = reduced_index_[at(q)]; rq >= 0) rhs[q] = reduced_solution[rq];
  for (std::size_t j = 0; j < slacks_.size(); ++j) {
    const Slack& sl = slacks_[j];
    rhs[sl.s] = slack_solution_[2 * j];
    if (sl.two_by_two) rhs[sl.t] = slack_solution_[2 * j + 1];
  }
}

}  // namespace pitwall::engine
