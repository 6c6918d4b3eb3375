#pragma once
// Constraint families of an NLP (in the spirit of ifopt's ConstraintSet), for any NLP whose rows
// come in blocks - the lap NLP's intervals, the race NLP's laps - followed by the rows of the
// problem as a whole. A family is one descriptor: its name, whether it has rows in every block
// or only once per problem, how many rows (per block, so that a lap's epigraph rows can follow
// that lap's map), when a problem has it, and the bounds of its rows. RowLayout is the row
// layout generated from the families a problem has: block by block, and within a block family
// by family in enum order, then the per-problem families in enum order. From it come each
// family's rows, the family of a row (diagnostics), a key for warm starts and the remap of
// multipliers between two layouts.
//
// `Family` is an enum with the families in row order and a last value kCount. Building a layout
// allocates; its queries do not (they are safe in NLP callbacks).
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

namespace pitwall::engine {

enum class RowExtent {
  kPerBlock,    // rows in every block (an interval of a lap, a lap of a race)
  kPerProblem,  // rows once, after all the blocks
};

struct RowBounds {
  double lo, hi;
};

template <typename Family>
inline constexpr int kFamilyCountOf = static_cast<int>(Family::kCount);

// One family of a problem whose presence, row counts and bounds depend on a `Context`.
template <typename Family, typename Context>
struct RowFamily {
  Family family;
  std::string_view name;         // identifier, e.g. in diagnostics: "fuel_power"
  std::string_view description;  // for a person: "fuel power limit (27)"
  RowExtent extent;
  // Rows of the family in `block` (per problem: block -1); nullptr: one row.
  int (*rows)(const Context&, int block);
  bool (*present)(const Context&);
  // Bounds of row k of the family in `block` (per problem: block -1).
  RowBounds (*bounds)(const Context&, int block, int k);
};

template <typename Family, typename Context>
using RowFamilyTable = std::array<RowFamily<Family, Context>, kFamilyCountOf<Family>>;

// The table lists the families in enum order (checked at compile time by its users).
template <typename Family, typename Context>
constexpr bool in_family_order(const RowFamilyTable<Family, Context>& table) {
  for (int f = 0; f < kFamilyCountOf<Family>; ++f)
    if (static_cast<int>(table[f].family) != f) return false;
  return true;
}

template <typename Family>
class RowLayout {
 public:
  static constexpr int kFamilies = kFamilyCountOf<Family>;
  using Flags = std::array<bool, kFamilies>;
  using Extents = std::array<RowExtent, kFamilies>;

  RowLayout() = default;
  // `count(family, block)`: the rows of a present family in a block (per problem: block -1).
  template <typename Count>
  RowLayout(int blocks, const Flags& present, const Extents& extent, Count&& count)
      : present_(present), extent_(extent), blocks_(blocks) {
    // Segment (b, f) - family f's rows in block b, b == blocks: the per-problem rows - starts at
    // start_[b * kFamilies + f] and ends where the next segment starts (the last, at the end).
    start_.resize(static_cast<std::size_t>(first_segment(blocks + 1)) + 1);
    int row = 0;
    for (int b = 0; b <= blocks; ++b) {
      const RowExtent here = b < blocks ? RowExtent::kPerBlock : RowExtent::kPerProblem;
      for (int f = 0; f < kFamilies; ++f) {
        start_[first_segment(b) + f] = row;
        if (present[f] && extent[f] == here)
          row += std::max(0, count(static_cast<Family>(f), b < blocks ? b : -1));
      }
    }
    start_.back() = row;
  }

  int blocks() const { return blocks_; }
  int rows() const { return start_.empty() ? 0 : start_.back(); }
  bool has(Family f) const { return present_[index(f)]; }
  RowExtent extent(Family f) const { return extent_[index(f)]; }
  // Rows of family f in `block` (a per-problem family: its rows, whatever the block).
  int count(Family f, int block = 0) const {
    if (!has(f)) return 0;
    const int s = segment(f, block);
    return start_[s + 1] - start_[s];
  }
  // Row k of family f in `block` (a per-problem family: its row k, whatever the block); -1 when
  // the layout does not have f.
  int row(Family f, int block = 0, int k = 0) const {
    return has(f) ? start_[segment(f, block)] + k : -1;
  }
  // First row of `block`, and the end of its rows; block == blocks(): the per-problem rows.
  int block_begin(int block) const { return start_[first_segment(block)]; }
  int block_end(int block) const { return start_[first_segment(block + 1)]; }

  // The family of `row`, its block (-1 for a per-problem row) and its index k in the family's
  // rows of that block; Family::kCount for a row outside the layout.
  Family family_of_row(int row, int* block, int* k = nullptr) const {
    if (row < 0 || row >= rows()) {
      *block = -1;
      if (k) *k = -1;
      return Family::kCount;
    }
    // The last segment starting at or before `row` (empty segments start there too).
    const auto it = std::upper_bound(start_.begin(), start_.end(), row) - 1;
    const int s = static_cast<int>(it - start_.begin());
    *block = s / kFamilies < blocks_ ? s / kFamilies : -1;
    if (k) *k = row - *it;
    return static_cast<Family>(s % kFamilies);
  }

  // A number that changes whenever the layout does (a warm start must match it): a hash of the
  // families present and every segment's start.
  std::size_t key() const {
    std::uint64_t h = 1469598103934665603ull;
    auto mix = [&](std::uint64_t v) { h = (h ^ v) * 1099511628211ull; };
    mix(static_cast<std::uint64_t>(blocks_));
    for (int f = 0; f < kFamilies; ++f)
      mix((present_[f] ? 2u : 0u) | (extent_[f] == RowExtent::kPerProblem ? 1u : 0u));
    for (int s : start_) mix(static_cast<std::uint32_t>(s));
    return static_cast<std::size_t>(h);
  }

  // Row values (multipliers) of `from` carried to this layout, into out[0, rows()): a family
  // with as many rows in a block (or per problem) in both layouts keeps its values there; any
  // other row gets fill(family, block, k, rows of the family there) - the family's rows in a
  // block whose map changed, a family only this layout has. With other block counts, every row
  // is filled.
  template <typename Fill>
  void remap_from(const RowLayout& from, const double* values, double* out, Fill&& fill) const {
    const bool same_blocks = from.blocks_ == blocks_;
    for (int b = 0; b <= blocks_; ++b)
      for (int f = 0; f < kFamilies; ++f) {
        const Family family = static_cast<Family>(f);
        const RowExtent here = b < blocks_ ? RowExtent::kPerBlock : RowExtent::kPerProblem;
        if (!has(family) || extent_[f] != here) continue;
        const int block = b < blocks_ ? b : -1;
        const int n = count(family, block);
        const bool keep = same_blocks && from.has(family) && from.extent_[f] == extent_[f] &&
                          from.count(family, block) == n;
        for (int k = 0; k < n; ++k)
          out[row(family, block, k)] =
              keep ? values[from.row(family, block, k)] : fill(family, block, k, n);
      }
  }

 private:
  static constexpr int index(Family f) { return static_cast<int>(f); }
  static constexpr int first_segment(int block) { return block * kFamilies; }
  int segment(Family f, int block) const {
    const int b = extent_[index(f)] == RowExtent::kPerProblem ? blocks_ : block;
    return first_segment(b) + index(f);
  }

  Flags present_{};
  Extents extent_{};
  int blocks_ = 0;
  std::vector<int> start_;
};

// The layout of the families of `table` that are present under `context`.
template <typename Family, typename Context>
RowLayout<Family> make_row_layout(const RowFamilyTable<Family, Context>& table,
                                  const Context& context, int blocks) {
  typename RowLayout<Family>::Flags present{};
  typename RowLayout<Family>::Extents extent{};
  for (const auto& d : table) {
    present[static_cast<int>(d.family)] = d.present(context);
    extent[static_cast<int>(d.family)] = d.extent;
  }
  return RowLayout<Family>(blocks, present, extent, [&](Family f, int block) {
    const auto& d = table[static_cast<int>(f)];
    return d.rows ? d.rows(context, block) : 1;
  });
}

// Writes every row's bounds from the table into g_l, g_u (sized layout.rows()).
template <typename Family, typename Context>
void fill_row_bounds(const RowFamilyTable<Family, Context>& table, const Context& context,
                     const RowLayout<Family>& layout, double* g_l, double* g_u) {
  for (const auto& d : table) {
    if (!layout.has(d.family)) continue;
    const bool per_problem = d.extent == RowExtent::kPerProblem;
    for (int b = 0; b < (per_problem ? 1 : layout.blocks()); ++b) {
      const int block = per_problem ? -1 : b;
      const int first = layout.row(d.family, block), rows = layout.count(d.family, block);
      if (first < 0) continue;
      for (int k = 0; k < rows; ++k) {
        const RowBounds r = d.bounds(context, block, k);
        g_l[first + k] = r.lo;
        g_u[first + k] = r.hi;
      }
    }
  }
}

}  // namespace pitwall::engine
