#include "cli/output.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <vector>

#include "engine/model/error.hpp"

namespace pitwall::cli {
namespace {

// A quantity with a unit smaller than this is solver noise in every unit the reports use
// (Ipopt's tolerance is 1e-8 for the race, 1e-6 for the lap; constraints hold to 1e-9 .. 1e-6):
// a table shows it as 0. Values without a unit (a constraint violation, a fitted parameter or
// its standard error) keep their four significant digits.
constexpr double kSolverNoise = 1e-6;

// The unit of a quantity named as the reports name them: the last part of "race_time_s" or of
// "race_time_s (map)", or what follows ", " in "full-race NLP: wall time, s". Rates
// ("dt_dfuel_s_per_mj") and names without a unit give an empty unit.
std::string unit_of(const std::string& name) {
  if (const auto comma = name.rfind(", "); comma != std::string::npos)
    return name.substr(comma + 2);
  const std::string word = name.substr(0, name.find(' '));
  if (word.find("_per_") != std::string::npos) return {};
  const auto underscore = word.rfind('_');
  return underscore == std::string::npos ? std::string() : word.substr(underscore + 1);
}

// Decimals per unit: lap and race times to the millisecond, energies to the kJ, masses to the
// gram, speeds to 0.1 km/h; nullopt: no unit known.
std::optional<int> decimals_of(const std::string& unit) {
  static const std::map<std::string, int> decimals = {
      {"s", 3},   {"ms", 1},  {"mj", 3}, {"kg", 3},  {"pct", 3}, {"kph", 1},
      {"mps", 2}, {"m", 1},   {"km", 3}, {"deg", 1}, {"kw", 1},  {"w", 1},
      {"j", 1},   {"rad", 4}, {"mm", 1}, {"g", 3},   {"n", 1},   {"hz", 2}};
  const auto it = decimals.find(unit);
  if (it == decimals.end()) return std::nullopt;
  return it->second;
}

std::string number_text(double d, const std::string& unit) {
  char buf[64];
  if (const auto decimals = decimals_of(unit)) {
    if (std::abs(d) < kSolverNoise) d = 0.0;
    std::snprintf(buf, sizeof buf, "%.*f", *decimals, d);
    std::string s = buf;
    // A value that rounds to zero is zero, not "-0.000".
    if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
    return s;
  }
  if (d == 0.0) return "0";
  // No unit: three decimals, or four significant digits when that would hide the value.
  std::snprintf(buf, sizeof buf, std::abs(d) >= 1e5 || std::abs(d) < 1e-3 ? "%.4g" : "%.3f", d);
  return buf;
}

std::string cell_text(const nlohmann::json& v, const std::string& unit) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_float()) return number_text(v.get<double>(), unit);
  if (v.is_null()) return "-";
  return v.dump();
}

std::string csv_cell(const nlohmann::json& v) {
  if (v.is_null()) return "";
  const std::string s = v.is_string() ? v.get<std::string>() : v.dump();
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string table_name(const api::Table& t, std::size_t index) {
  return t.name.empty() ? "table-" + std::to_string(index + 1) : t.name;
}

// The tables --table selects: all of them, or the one named.
std::vector<const api::Table*> selected(const api::Report& report, const std::string& name) {
  std::vector<const api::Table*> out;
  if (name.empty()) {
    for (const auto& t : report.tables) out.push_back(&t);
    return out;
  }
  std::string names;
  for (std::size_t i = 0; i < report.tables.size(); ++i) {
    if (table_name(report.tables[i], i) == name) return {&report.tables[i]};
    names += (names.empty() ? "" : ", ") + table_name(report.tables[i], i);
  }
  throw engine::InputError("--table", "this command has no table named '" + name + "'",
                           names.empty() ? "no tables" : "one of: " + names);
}

void print_csv(const api::Table& t, std::ostream& out) {
  for (std::size_t c = 0; c < t.columns.size(); ++c) {
    out << (c ? "," : "") << csv_cell(t.columns[c]);
  }
  out << "\n";
  for (const auto& row : t.rows) {
    // Every row has the header's fields, however many cells the table gave it.
    for (std::size_t c = 0; c < t.columns.size(); ++c) {
      out << (c ? "," : "") << (c < row.size() ? csv_cell(row[c]) : std::string());
    }
    out << "\n";
  }
}

std::size_t line_width(const std::vector<std::size_t>& width,
                       const std::vector<std::size_t>& cols) {
  std::size_t total = 0;
  for (auto c : cols) total += width[c];
  return total + 2 * (cols.empty() ? 0 : cols.size() - 1);
}

void print_table(const api::Table& t, bool wide, std::ostream& out) {
  // In a table of quantities (rows "quantity, value..."), each row's label carries the unit.
  const bool quantity_rows = !t.columns.empty() && t.columns[0] == "quantity";
  std::vector<std::size_t> width(t.columns.size(), 0);
  std::vector<std::vector<std::string>> text;
  for (std::size_t c = 0; c < t.columns.size(); ++c) width[c] = t.columns[c].size();
  for (const auto& row : t.rows) {
    auto& r = text.emplace_back();
    const std::string row_unit = quantity_rows && !row.empty() && row[0].is_string()
                                     ? unit_of(row[0].get<std::string>())
                                     : std::string();
    for (std::size_t c = 0; c < t.columns.size(); ++c) {
      const std::string unit = quantity_rows ? row_unit : unit_of(t.columns[c]);
      r.push_back(c < row.size() ? cell_text(row[c], unit) : std::string("-"));
      width[c] = std::max(width[c], r.back().size());
    }
  }
  // The columns shown: all with --wide; else the table's brief ones, then as many as fit.
  std::vector<std::size_t> shown;
  for (std::size_t c = 0; c < t.columns.size(); ++c) {
    if (wide || t.brief.empty() ||
        std::find(t.brief.begin(), t.brief.end(), t.columns[c]) != t.brief.end())
      shown.push_back(c);
  }
  while (!wide && shown.size() > 1 && line_width(width, shown) > kTableWidth) shown.pop_back();

  if (!t.title.empty()) out << t.title << "\n";
  auto line = [&](const std::vector<std::string>& cells) {
    for (std::size_t k = 0; k < shown.size(); ++k) {
      const std::size_t c = shown[k];
      if (k) out << "  ";
      const std::size_t pad = width[c] - cells[c].size();
      // Left-align the first column (labels), right-align the rest (numbers).
      if (k == 0) {
        out << cells[c] << std::string(k + 1 == shown.size() ? 0 : pad, ' ');
      } else {
        out << std::string(pad, ' ') << cells[c];
      }
    }
    out << "\n";
  };
  line(t.columns);
  out << std::string(line_width(width, shown), '-') << "\n";
  for (const auto& r : text) line(r);
  if (const std::size_t hidden = t.columns.size() - shown.size(); hidden > 0)
    out << "(" << hidden << " more column" << (hidden == 1 ? "" : "s") << ": --wide)\n";
}

// A note, wrapped at spaces to the table width; continuation lines are indented.
void print_note(const std::string& note, std::ostream& out) {
  std::size_t column = 0;
  std::size_t b = 0;
  while (b < note.size()) {
    std::size_t e = note.find(' ', b);
    if (e == std::string::npos) e = note.size();
    const std::size_t word = e - b;
    if (column > 0 && column + 1 + word > kTableWidth) {
      out << "\n  ";
      column = 2;
    } else if (column > 0) {
      out << ' ';
      ++column;
    }
    out << note.substr(b, word);
    column += word;
    b = e + 1;
  }
  out << "\n";
}

}  // namespace

OutputOptions output_options(const Args& args) {
  OutputOptions o;
  o.format = args.get_or("format", o.format);
  o.table = args.get_or("table", "");
  o.wide = args.has("wide");
  return o;
}

void print_report(const api::Report& report, const OutputOptions& options, std::ostream& out) {
  const auto tables = selected(report, options.table);  // an unknown name is an error in any format
  if (options.format == "json") {
    out << report.document.dump(2) << "\n";
    return;
  }
  if (options.format == "csv") {
    if (!tables.empty()) print_csv(*tables.front(), out);
    return;
  }
  for (std::size_t i = 0; i < tables.size(); ++i) {
    if (i) out << "\n";
    print_table(*tables[i], options.wide, out);
  }
  for (const auto& n : report.notes) print_note(n, out);
}

std::string clock_text(double seconds) {
  if (!std::isfinite(seconds) || seconds <= 0) return "-";
  const long s = std::lround(seconds);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ldh%02ldm%02lds", s / 3600, (s / 60) % 60, s % 60);
  return buf;
}

}  // namespace pitwall::cli
