#pragma once
// The slack rows of Ipopt's augmented system, eliminated before the sparse factorisation.
//
// Ipopt 3.11 hands its linear solver the full augmented system (IpStdAugSystemSolver.cpp)
//   [ W + Σx + δx I      0        Jc^T   Jd^T ]   x
//   [      0        Σs + δx I      0     -I   ]   s    (one slack per inequality row)
//   [     Jc            0        -δc I     0  ]   y_c
//   [     Jd           -I          0    -δd I ]   y_d
// For the lap NLP the inequality rows (grip ellipses, power limits) are 5 of every 6
// constraint rows, so the s block is 5 357 of the 18 213 rows at 5 m. A slack row s has only
// its diagonal d = Σs + δx > 0 and one entry b (= −1) to its row t of y_d; MUMPS amalgamates
// these leaves into larger fronts, where they cost within-front eliminations. Here each is
// eliminated exactly, by one of the two pivots a threshold-pivoting LDLᵀ would choose
// (Bunch-Kaufman), decided per factorisation:
//   d ≥ |b| (an active inequality, Σs large): the 1×1 pivot d,
//     K_tt ← K_tt − b²/d,  r_t ← r_t − (b/d) r_s,  x_s = (r_s − b x_t)/d;
//   d < |b| (an inactive one, Σs small): the 2×2 pivot M = [d b; b c] on (s, t), c = K_tt,
//     K_xx ← K_xx − m_tt J_tᵀJ_t,  r_x ← r_x − J_tᵀ(m_ts r_s + m_tt r_t)  (m = M⁻¹),
//     and row t is left in the reduced system as a decoupled −1 (its solution set afterwards).
// Either way the growth is bounded by 1 (|b|/d ≤ 1, |m_tt| ≤ 1/|b|), and the inertia is
// unchanged: the 1×1 pivot is positive and t keeps its place; the 2×2 pivot has det < 0 (one
// positive, one negative eigenvalue) and the −1 left for t supplies the negative one. So
// MUMPS's count of negative pivots on the reduced system is the full system's (Sylvester's
// law of inertia), which is what Ipopt's inertia test reads. J_tᵀJ_t falls inside the Hessian
// pattern for the lap NLP; the analysis adds any entries it lacks.
//
// The rows are found from the pattern alone (an index with a diagonal whose only off-diagonal
// entries go to one other row t, t not such an index itself, t with no other such index and at
// most kMaxCondensedDegree other neighbours — the per-lap energy rows are dense and stay), not
// from Ipopt's block layout, so this is a plain sparse-matrix operation. Such an index need not
// be a slack: a variable with one row and no curvature (the race NLP's T_nom of a one-piece
// map) has the same pattern, and d = 0 until Ipopt perturbs it, which the 2×2 pivot takes
// (det = −b² < 0). Values that make neither pivot valid (d < 0, d = b = 0, M not
// indefinite, non-finite) make `reduce` return false: the
// caller factorises the full system instead. Measured on the Bahrain lap (docs/lap-solver.md):
// 12 856 rows left, half the factorisation's flops and time.
#include <cstddef>
#include <vector>

namespace pitwall::engine {

class SlackElimination {
 public:
  // A row t with more neighbours than this keeps its slack (J_tᵀJ_t would be dense).
  static constexpr int kMaxCondensedDegree = 64;

  // The pattern as MA27/MUMPS triplets: 1-based, entries of one or both triangles, duplicates
  // summed. Only the pattern is read here.
  SlackElimination(int n, const int* irn, const int* jcn, std::size_t nnz);

  int n() const { return n_; }
  int eliminated() const { return static_cast<int>(slacks_.size()); }
  int reduced_n() const { return reduced_n_; }
  // The reduced system's pattern (1-based triplets over the kept rows, renumbered in order).
  const std::vector<int>& reduced_irn() const { return reduced_irn_; }
  const std::vector<int>& reduced_jcn() const { return reduced_jcn_; }

  // The reduced matrix's values from the full matrix's (in the pattern's triplet order); false
  // if some slack admits neither pivot. Keeps the pivots for the next solves.
  bool reduce(const double* values, std::vector<double>& reduced);
  // How many slacks the last `reduce` eliminated with the 2×2 pivot.
  int two_by_two_pivots() const { return two_by_two_; }

  // A full right-hand side → the reduced one (`reduced` has reduced_n() entries).
  void reduce_rhs(const double* rhs, double* reduced) const;
  // The reduced solution and the full right-hand side → the full solution, in place of `rhs`.
  void recover(const double* reduced_solution, double* rhs);

 private:
  struct Slack {
    int s = 0;                                   // eliminated row (0-based)
    int t = 0;                                   // its only neighbour (0-based)
    int t_diagonal = 0;                          // reduced triplet holding K_tt
    int partners_begin = 0, partners_end = 0;    // t's other neighbours, in partners_
    int couplings_begin = 0, couplings_end = 0;  // t's coupling triplets, in couplings_
    int pairs_begin = 0;                         // reduced triplets of J_tᵀJ_t, in pair_slot_
    // From the last `reduce`:
    bool two_by_two = false;
    double d = 0.0, b = 0.0;                    // 1×1: pivot and coupling
    double m_ss = 0.0, m_st = 0.0, m_tt = 0.0;  // 2×2: the inverse of [d b; b c]
  };
  struct Coupling {
    int triplet = 0;  // full triplet (t, partner)
    int partner = 0;  // index into partners_
  };
  enum class Kind : unsigned char { kKept, kSlackDiagonal, kSlackCoupling };

  int n_ = 0;
  int reduced_n_ = 0;
  int two_by_two_ = 0;
  std::vector<int> reduced_index_;  // per full row: its reduced row, or -1 if eliminated
  std::vector<Slack> slacks_;
  std::vector<Kind> kind_;             // per full triplet
  std::vector<int> destination_;       // per full triplet: reduced triplet (kKept) or slack
  std::vector<int> partners_;          // reduced rows of the neighbours of each t
  std::vector<double> partner_value_;  // J_t entries of the last `reduce`
  std::vector<Coupling> couplings_;
  std::vector<int> pair_slot_;          // per slack: reduced triplets of partner pairs (a ≥ b)
  std::vector<double> slack_solution_;  // scratch of `recover`
  std::vector<int> reduced_irn_, reduced_jcn_;
};

}  // namespace pitwall::engine
