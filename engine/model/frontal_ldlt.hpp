#pragma once
// A frontal LDLᵀ factorisation with threshold (Bunch-Kaufman) pivoting, for the banded KKT
// systems of the lap NLP.
//
// Why not MUMPS for this: the reduced KKT system of a 5 m Bahrain lap (12 856 rows after the
// slack rows are eliminated, engine/model/slack_elimination.hpp) is banded — every row couples
// one interval to its neighbours — apart from the periodic wrap and four dense lap rows. MUMPS's
// nested-dissection tree for it has ~680 small fronts and its factorisation (7.7 M flops) takes
// ~5.5 ms, almost all of it per-front overhead: in a reverse Cuthill-McKee order the same matrix
// needs 1.3 M flops, and MUMPS on that order is slower still (4 284 fronts). HSL's MA27/MA57,
// which Ipopt would take through the same hook, are not packaged. A banded matrix wants one
// front that slides along the band (Irons' frontal method, as in HSL MA42), which is what
// this is: rows in reverse Cuthill-McKee order, each dense row after its last neighbour, assembled
// one by one into a small dense front; each variable is eliminated as soon as it is fully summed
// and passes the pivot test — a 1×1 pivot if |a_cc| ≥ u·max|a_ic|, else a 2×2 pivot with its
// largest fully summed neighbour if it passes MA57's test — otherwise it waits in the front (a
// delayed pivot) for later updates. Whatever is left at the end is one dense block, factorised by
// LAPACK's Bunch-Kaufman (dsytrf). The inertia is counted from the pivots (Sylvester's law), as
// Ipopt's inertia correction needs it.
#include <cstddef>
#include <vector>

namespace pitwall::engine {

class FrontalLdlt {
 public:
  enum class Status { kOk, kSingular };

  // The pattern as MA27/MUMPS triplets (1-based, one or both triangles, duplicates summed).
  FrontalLdlt(int n, const int* irn, const int* jcn, std::size_t nnz);

  int n() const { return n_; }
  // Half-bandwidth of the order (dense rows excluded) and the number of dense rows, each put
  // right after its last neighbour in the band.
  int bandwidth() const { return bandwidth_; }
  int dense_rows() const { return dense_rows_; }

  // Factorises the matrix with these values (the pattern's triplet order) and the pivot
  // tolerance u in (0, 1] (Ipopt asks 1e-6, raised towards 0.1 after inaccurate solves; 1 takes
  // only pivots no smaller than the rest of their column). kSingular: a zero column, or a
  // singular final block.
  Status factorise(const double* values, double pivot_tolerance);
  int negative_eigenvalues() const { return negative_; }
  int largest_front() const { return largest_front_; }
  int delayed_pivots() const { return delayed_; }
  // Variables left to the final dense block (LAPACK's Bunch-Kaufman) by the last factorisation.
  int final_block_size() const { return static_cast<int>(final_vars_.size()); }

  // Solves with the last factorisation, in place.
  void solve(double* rhs);

 private:
  struct Pivot {
    int a = 0, b = -1;                 // variables (new order); b < 0 for a 1×1 pivot
    double d00 = 0, d01 = 0, d11 = 0;  // D⁻¹ (symmetric 1×1 or 2×2)
    int begin = 0, end = 0;            // its column entries in col_var_
    int value_begin = 0;               // and their values in col_value_ (one or two per entry)
  };

  void order(const std::vector<std::vector<int>>& adjacent);
  int add_to_front(int var);
  void remove_from_front(int slot);
  double& f(int row, int col) {
    return front_[static_cast<std::size_t>(col) * capacity_ + static_cast<std::size_t>(row)];
  }
  void grow_front();
  double column_max(int slot, int skip) const;
  enum class Outcome { kEliminated, kDelayed, kZeroColumn };
  Outcome try_pivot(int slot, double u);
  void eliminate_1x1(int p);
  void eliminate_2x2(int p, int q);
  Status factorise_final_block();

  int n_ = 0;
  int bandwidth_ = 0;
  int dense_rows_ = 0;
  std::vector<int> new_of_old_, old_of_new_;
  std::vector<char> dense_;  // per variable (old order): a dense row
  // Entries of row k (new order) with column ≥ k, and the triplet each comes from.
  std::vector<int> row_start_, entry_col_, entry_triplet_;

  // The front: variables in slots 0..size_-1, a dense symmetric matrix (both halves).
  std::size_t capacity_ = 0;
  int size_ = 0;
  std::vector<double> front_;
  std::vector<int> slot_var_, var_slot_;
  std::vector<char> summed_;     // per variable: fully summed (its row has been assembled)
  std::vector<int> candidates_;  // fully summed variables still in the front

  std::vector<Pivot> pivots_;
  std::vector<int> col_var_;
  std::vector<double> col_value_;  // 1 value per entry (1×1), 2 (2×2)
  // The final dense block: its variables, Bunch-Kaufman factors and pivots.
  std::vector<int> final_vars_;
  std::vector<double> final_factor_;
  std::vector<int> final_ipiv_;
  std::vector<double> work_, rhs_new_;

  int negative_ = 0;
  int largest_front_ = 0;
  int delayed_ = 0;
};

}  // namespace pitwall::engine
