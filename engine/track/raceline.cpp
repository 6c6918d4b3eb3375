#include "engine/track/raceline.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numeric>
#include <optional>

#include <fmt/format.h>

#include "engine/model/error.hpp"

namespace pitwall::engine::track {
namespace {

// Problems in cells are collected (up to this many) so that one run shows most of what is
// wrong; structural problems (header, columns) stop the parse at once.
constexpr std::size_t kMaxReportedProblems = 10;

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) {
    s.remove_suffix(1);
  }
  return s;
}

std::vector<std::string_view> split_cells(std::string_view line) {
  std::vector<std::string_view> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(
        trim(line.substr(start, comma == std::string_view::npos ? line.npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return cells;
}

std::string where(const std::string& source, std::size_t line) {
  return source + ":" + std::to_string(line);
}

// Parses a whole cell as a double; nullopt when it is not a number.
std::optional<double> parse_number(std::string_view cell) {
  if (!cell.empty() && cell.front() == '+') cell.remove_prefix(1);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), value);
  if (ec != std::errc() || end != cell.data() + cell.size() || cell.empty()) return std::nullopt;
  return value;
}

struct Columns {
  std::vector<std::string> names;
  int x = -1, y = -1, w_right = -1, w_left = -1, slope = -1;
};

std::string known_columns() {
  return std::string(kColumnX) + ", " + kColumnY + ", optional " + kColumnWidthRight + " and " +
         kColumnWidthLeft + " (both or neither), optional " + kColumnSlope;
}

Columns parse_header(std::string_view line, const std::string& source, std::size_t line_no) {
  std::string_view body = trim(line);
  if (!body.empty() && body.front() == '#') body.remove_prefix(1);
  Columns c;
  for (const auto cell : split_cells(body)) {
    const std::string name(cell);
    if (parse_number(cell)) {
      throw InputError(where(source, line_no),
                       "the first line must name the columns, found the number '" + name + "'",
                       "a header such as '# x_m,y_m'");
    }
    int* slot = nullptr;
    if (name == kColumnX) slot = &c.x;
    if (name == kColumnY) slot = &c.y;
    if (name == kColumnWidthRight) slot = &c.w_right;
    if (name == kColumnWidthLeft) slot = &c.w_left;
    if (name == kColumnSlope) slot = &c.slope;
    if (slot == nullptr) {
      throw InputError(where(source, line_no), "unknown column '" + name + "'", known_columns());
    }
    if (*slot >= 0) {
      throw InputError(where(source, line_no), "column '" + name + "' appears twice",
                       "each column once");
    }
    *slot = static_cast<int>(c.names.size());
    c.names.push_back(name);
  }
  for (const auto& [slot, name] : {std::pair{c.x, kColumnX}, std::pair{c.y, kColumnY}}) {
    if (slot < 0) {
      throw InputError(where(source, line_no), std::string("missing column '") + name + "'",
                       known_columns());
    }
  }
  if ((c.w_right < 0) != (c.w_left < 0)) {
    throw InputError(where(source, line_no), "track widths need both width columns",
                     known_columns());
  }
  return c;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<long>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

double distance(const Raceline& r, std::size_t a, std::size_t b) {
  return std::hypot(r.x_m[b] - r.x_m[a], r.y_m[b] - r.y_m[a]);
}

void drop_last_point(Raceline& r) {
  r.x_m.pop_back();
  r.y_m.pop_back();
  r.file_line.pop_back();
  if (r.has_widths) {
    r.width_right_m.pop_back();
    r.width_left_m.pop_back();
  }
  if (r.has_slope) r.slope_rad.pop_back();
}

// Geometry checks on the parsed points: enough points, no duplicates, a closed loop.
void check_geometry(Raceline& r) {
  const auto count_problem = [&](std::size_t n) {
    return InputError(r.source, "has " + std::to_string(n) + " points",
                      "at least " + std::to_string(kMinLinePoints) + " points");
  };
  if (r.size() < kMinLinePoints) throw count_problem(r.size());

  std::vector<double> spacing(r.size() - 1);
  for (std::size_t j = 1; j < r.size(); ++j) spacing[j - 1] = distance(r, j - 1, j);
  const double step = median(spacing);
  if (!(step > 0.0)) {
    throw InputError(r.source, "all points coincide", "distinct points in driving order");
  }
  const double tol = kDuplicateSpacingFraction * step;
  const std::string tol_text = fmt::format("{:.3f}", tol) + " m (" +
                               fmt::format("{:.0f}", 100.0 * kDuplicateSpacingFraction) +
                               " % of the median spacing " + fmt::format("{:.3f}", step) + " m)";

  // An explicit repeat of the first point closes the loop the other common way: accept it.
  if (distance(r, r.size() - 1, 0) < tol) {
    drop_last_point(r);
    r.dropped_closing_repeat = true;
    if (r.size() < kMinLinePoints) throw count_problem(r.size());
  }

  std::vector<FieldProblem> problems;
  for (std::size_t j = 1; j < r.size() && problems.size() < kMaxReportedProblems; ++j) {
    if (distance(r, j - 1, j) < tol) {
      problems.push_back({where(r.source, r.file_line[j]),
                          "point (" + fmt::format("{:.3f}", r.x_m[j]) + ", " +
                              fmt::format("{:.3f}", r.y_m[j]) + ") duplicates the point on line " +
                              std::to_string(r.file_line[j - 1]),
                          "consecutive points at least " + tol_text + " apart"});
    }
  }
  // Non-consecutive duplicates (the line passes through the same point twice): sweep the points
  // in x order and compare each with those less than `tol` further along x.
  std::vector<std::size_t> order(r.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return r.x_m[a] != r.x_m[b] ? r.x_m[a] < r.x_m[b] : a < b;
  });
  for (std::size_t i = 0; i < order.size() && problems.size() < kMaxReportedProblems; ++i) {
    for (std::size_t k = i + 1; k < order.size() && r.x_m[order[k]] - r.x_m[order[i]] < tol; ++k) {
      const std::size_t a = std::min(order[i], order[k]);
      const std::size_t b = std::max(order[i], order[k]);
      if (b == a + 1 || distance(r, a, b) >= tol) continue;  // consecutive: reported above
      problems.push_back({where(r.source, r.file_line[b]),
                          "point (" + fmt::format("{:.3f}", r.x_m[b]) + ", " +
                              fmt::format("{:.3f}", r.y_m[b]) + ") duplicates the point on line " +
                              std::to_string(r.file_line[a]),
                          "points at least " + tol_text + " apart"});
    }
  }
  if (!problems.empty()) throw InputError(std::move(problems));

  double loop_m = distance(r, r.size() - 1, 0);
  for (const double d : spacing) loop_m += d;
  if (!(loop_m <= kMaxLoopLengthM)) {
    throw InputError(r.source, "the loop is " + fmt::format("{:.3f}", loop_m) + " m long",
                     "at most " + fmt::format("{:.0f}", kMaxLoopLengthM) + " m");
  }
  const double gap = distance(r, r.size() - 1, 0);
  if (gap > kMaxClosingGapSpacings * step) {
    throw InputError(
        where(r.source, r.file_line.back()),
        "the line is not closed: its last point is " + fmt::format("{:.3f}", gap) +
            " m from the first point (line " + std::to_string(r.file_line.front()) + ")",
        "closing gap at most " + fmt::format("{:.0f}", kMaxClosingGapSpacings) +
            " x the median spacing = " + fmt::format("{:.3f}", kMaxClosingGapSpacings * step) +
            " m");
  }
}

}  // namespace

Raceline parse_raceline_csv(std::string_view text, const std::string& source) {
  Raceline r;
  r.source = source;
  std::optional<Columns> columns;
  std::vector<FieldProblem> problems;
  std::size_t line_no = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    const std::string_view body = trim(line);
    if (body.empty()) continue;
    if (!columns) {
      columns = parse_header(body, source, line_no);
      r.has_widths = columns->w_right >= 0;
      r.has_slope = columns->slope >= 0;
      continue;
    }
    if (body.front() == '#') continue;  // a comment after the header
    const auto cells = split_cells(body);
    if (cells.size() != columns->names.size()) {
      std::string names;
      for (const auto& n : columns->names) names += (names.empty() ? "" : ",") + n;
      problems.push_back({where(source, line_no), "has " + std::to_string(cells.size()) + " cells",
                          std::to_string(columns->names.size()) + " cells (" + names + ")"});
    } else {
      std::vector<double> values(cells.size(), 0.0);
      bool ok = true;
      for (std::size_t c = 0; c < cells.size(); ++c) {
        const std::string& name = columns->names[c];
        const auto v = parse_number(cells[c]);
        std::string problem;
        if (!v) {
          problem =
              cells[c].empty() ? "is empty" : "'" + std::string(cells[c]) + "' is not a number";
        } else if (std::isnan(*v)) {
          problem = "is NaN";
        } else if (!std::isfinite(*v)) {
          problem = "is infinite";
        } else if ((name == kColumnWidthRight || name == kColumnWidthLeft) &&
                   (*v < 0.0 || *v > kMaxWidthM)) {
          problem = "width " + fmt::format("{:.3f}", *v) + " m is out of range";
        } else if (name == kColumnSlope && std::abs(*v) > kMaxAbsSlopeRad) {
          problem = "slope " + fmt::format("{:.3f}", *v) + " rad is out of range";
        }
        if (!problem.empty()) {
          ok = false;
          std::string limit = "a finite decimal number";
          if (name == kColumnWidthRight || name == kColumnWidthLeft) {
            limit = "0 <= width <= " + fmt::format("{:.0f}", kMaxWidthM) + " m";
          }
          if (name == kColumnSlope)
            limit = "|slope| <= " + fmt::format("{:.2f}", kMaxAbsSlopeRad) + " rad";
          problems.push_back({where(source, line_no) + " column " + name, problem, limit});
        } else {
          values[c] = *v;
        }
      }
      if (ok) {
        r.x_m.push_back(values[static_cast<std::size_t>(columns->x)]);
        r.y_m.push_back(values[static_cast<std::size_t>(columns->y)]);
        if (r.has_widths) {
          r.width_right_m.push_back(values[static_cast<std::size_t>(columns->w_right)]);
          r.width_left_m.push_back(values[static_cast<std::size_t>(columns->w_left)]);
        }
        if (r.has_slope) r.slope_rad.push_back(values[static_cast<std::size_t>(columns->slope)]);
        r.file_line.push_back(line_no);
      }
    }
    if (problems.size() >= kMaxReportedProblems) break;
  }
  if (!columns) {
    throw InputError(source, "is empty",
                     "a header line and at least " + std::to_string(kMinLinePoints) + " points");
  }
  if (!problems.empty()) throw InputError(std::move(problems));
  check_geometry(r);
  return r;
}

ArcLength closed_arc_length(const std::vector<double>& x_m, const std::vector<double>& y_m) {
  ArcLength a;
  const std::size_t n = x_m.size();
  a.s_m.resize(n, 0.0);
  for (std::size_t j = 1; j < n; ++j) {
    a.s_m[j] = a.s_m[j - 1] + std::hypot(x_m[j] - x_m[j - 1], y_m[j] - y_m[j - 1]);
  }
  a.length_m = n == 0 ? 0.0 : a.s_m[n - 1] + std::hypot(x_m[0] - x_m[n - 1], y_m[0] - y_m[n - 1]);
  return a;
}

}  // namespace pitwall::engine::track
