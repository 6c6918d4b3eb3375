// The constraint-family mechanism shared by the lap and race NLPs (engine/model/row_families.hpp)
// on a table of its own: blocks whose families have different row counts (some none), a family
// a problem lacks and per-problem rows; the layout, the family of every row, the key, the remap
// of multipliers and the row bounds.
#include <gtest/gtest.h>

#include <set>
#include <vector>

#include "engine/model/row_families.hpp"

namespace pitwall::engine {
namespace {

enum class F : int { kOne, kVaries, kAbsent, kTotals, kCount };

// Block b has b % 3 rows of kVaries (so block 0 has none); kTotals has two rows per problem.
struct Context {
  int blocks = 5;
  bool with_absent = false;
  int extra_in_block = -1;  // this block has one row more of kVaries
};

int varies(const Context& c, int block) {
  return block % 3 + (block == c.extra_in_block ? 1 : 0);
}

constexpr RowFamilyTable<F, Context> kTable = {{
    {F::kOne, "one", "one row per block", RowExtent::kPerBlock, nullptr,
     [](const Context&) { return true; },
     [](const Context&, int, int) {
       return RowBounds{0.0, 0.0};
     }},
    {F::kVaries, "varies", "rows by block", RowExtent::kPerBlock, varies,
     [](const Context&) { return true; },
     [](const Context&, int b, int k) {
       return RowBounds{-1.0 * b, 10.0 * b + k};
     }},
    {F::kAbsent, "absent", "only with_absent", RowExtent::kPerBlock, nullptr,
     [](const Context& c) { return c.with_absent; },
     [](const Context&, int, int) {
       return RowBounds{-5.0, 5.0};
     }},
    {F::kTotals, "totals", "two rows per problem", RowExtent::kPerProblem,
     [](const Context&, int) { return 2; }, [](const Context&) { return true; },
     [](const Context&, int b, int k) {
       return RowBounds{100.0 + b, 200.0 + k};
     }},
}};
static_assert(in_family_order(kTable));

RowLayout<F> layout(const Context& c) {
  return make_row_layout(kTable, c, c.blocks);
}

TEST(RowFamilies, BlocksInOrderFamiliesInOrderThenTheProblemRows) {
  const Context c;
  const RowLayout<F> l = layout(c);
  // Block b: kOne, then b % 3 rows of kVaries; then the two kTotals rows.
  int expected = 0;
  for (int b = 0; b < c.blocks; ++b) {
    EXPECT_EQ(l.block_begin(b), expected) << "block " << b;
    EXPECT_EQ(l.row(F::kOne, b), expected++);
    EXPECT_EQ(l.count(F::kVaries, b), b % 3);
    for (int k = 0; k < b % 3; ++k) EXPECT_EQ(l.row(F::kVaries, b, k), expected++);
    EXPECT_EQ(l.block_end(b), expected);
  }
  EXPECT_EQ(l.row(F::kTotals, 0, 0), expected);
  EXPECT_EQ(l.row(F::kTotals, 3, 1), expected + 1);  // per problem: whatever the block
  EXPECT_EQ(l.rows(), expected + 2);
  EXPECT_FALSE(l.has(F::kAbsent));
  EXPECT_EQ(l.row(F::kAbsent, 1), -1);
  EXPECT_EQ(l.count(F::kAbsent, 1), 0);
}

TEST(RowFamilies, EveryRowHasOneFamilyBlockAndIndex) {
  Context c;
  c.with_absent = true;
  const RowLayout<F> l = layout(c);
  std::set<int> seen;
  for (int f = 0; f < kFamilyCountOf<F>; ++f) {
    const F family = static_cast<F>(f);
    const bool per_problem = l.extent(family) == RowExtent::kPerProblem;
    for (int b = 0; b < (per_problem ? 1 : c.blocks); ++b) {
      const int block = per_problem ? -1 : b;
      for (int k = 0; k < l.count(family, block); ++k) {
        const int r = l.row(family, block, k);
        EXPECT_TRUE(seen.insert(r).second) << "row " << r << " taken twice";
        int got_block = -2, got_k = -2;
        EXPECT_EQ(l.family_of_row(r, &got_block, &got_k), family) << "row " << r;
        EXPECT_EQ(got_block, block) << "row " << r;
        EXPECT_EQ(got_k, k) << "row " << r;
      }
    }
  }
  EXPECT_EQ(static_cast<int>(seen.size()), l.rows());
  int block = 0;
  EXPECT_EQ(l.family_of_row(l.rows(), &block), F::kCount);
  EXPECT_EQ(l.family_of_row(-1, &block), F::kCount);
}

TEST(RowFamilies, KeyChangesWithAnyRowCountOrFamily) {
  const Context c;
  const RowLayout<F> base = layout(c);
  EXPECT_EQ(base.key(), layout(c).key());
  Context more = c;
  more.extra_in_block = 4;  // one row more in the last block only
  Context absent = c;
  absent.with_absent = true;
  Context fewer = c;
  fewer.blocks = 4;
  for (const Context& other : {more, absent, fewer}) EXPECT_NE(layout(other).key(), base.key());
}

TEST(RowFamilies, RemapKeepsFamiliesWithTheSameRowsAndFillsTheRest) {
  const Context c;
  Context to_c = c;
  to_c.with_absent = true;  // a family only the new layout has
  to_c.extra_in_block = 2;  // block 2 has another count of kVaries
  const RowLayout<F> from = layout(c), to = layout(to_c);
  std::vector<double> values(static_cast<std::size_t>(from.rows()));
  for (int r = 0; r < from.rows(); ++r) values[r] = 1.0 + r;
  std::vector<double> out(static_cast<std::size_t>(to.rows()), 0.0);
  int filled = 0;
  to.remap_from(from, values.data(), out.data(), [&](F f, int block, int k, int rows) {
    ++filled;
    return -1000.0 * (static_cast<int>(f) + 1) - 10.0 * block - k - 0.1 * rows;
  });
  for (int r = 0; r < to.rows(); ++r) {
    int block = 0, k = 0;
    const F f = to.family_of_row(r, &block, &k);
    const bool changed = f == F::kAbsent || (f == F::kVaries && block == 2);
    if (changed) {
      EXPECT_EQ(out[r],
                -1000.0 * (static_cast<int>(f) + 1) - 10.0 * block - k - 0.1 * to.count(f, block))
          << "row " << r;
    } else {
      EXPECT_EQ(out[r], values[from.row(f, block, k)]) << "row " << r;
    }
  }
  EXPECT_EQ(filled, c.blocks + 3);  // kAbsent in every block, block 2's three kVaries rows
  // Other block counts: nothing carries over.
  Context fewer = c;
  fewer.blocks = 4;
  const RowLayout<F> other = layout(fewer);
  std::vector<double> none(static_cast<std::size_t>(other.rows()), 0.0);
  other.remap_from(from, values.data(), none.data(), [](F, int, int, int) { return -7.0; });
  for (double v : none) EXPECT_EQ(v, -7.0);
}

TEST(RowFamilies, RowBoundsComeFromTheTable) {
  const Context c;
  const RowLayout<F> l = layout(c);
  std::vector<double> lo(static_cast<std::size_t>(l.rows()), 1e9), hi = lo;
  fill_row_bounds(kTable, c, l, lo.data(), hi.data());
  for (int r = 0; r < l.rows(); ++r) {
    int block = 0, k = 0;
    const F f = l.family_of_row(r, &block, &k);
    const RowBounds b = kTable[static_cast<int>(f)].bounds(c, block, k);
    EXPECT_EQ(lo[r], b.lo) << "row " << r;
    EXPECT_EQ(hi[r], b.hi) << "row " << r;
  }
  EXPECT_EQ(lo[l.row(F::kTotals, 0, 1)], 99.0);  // per problem: block -1
  EXPECT_EQ(hi[l.row(F::kVaries, 4, 0)], 40.0);
}

}  // namespace
}  // namespace pitwall::engine
