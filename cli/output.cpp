#include "cli/output.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace pitwall::cli {
namespace {

std::string cell_text(const nlohmann::json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_float()) {
    const double d = v.get<double>();
    char buf[64];
    // Enough digits for lap times to the millisecond and energies to the kJ.
    if (std::abs(d) >= 1e5 || (std::abs(d) < 1e-3 && d != 0.0)) {
      std::snprintf(buf, sizeof buf, "%.4g", d);
    } else {
      std::snprintf(buf, sizeof buf, "%.3f", d);
    }
    return buf;
  }
  if (v.is_null()) return "-";
  return v.dump();
}

std::string csv_escape(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

void print_table(const api::Table& t, std::ostream& out) {
  std::vector<std::size_t> width(t.columns.size(), 0);
  std::vector<std::vector<std::string>> text;
  for (std::size_t c = 0; c < t.columns.size(); ++c) width[c] = t.columns[c].size();
  for (const auto& row : t.rows) {
    auto& r = text.emplace_back();
    for (std::size_t c = 0; c < row.size() && c < width.size(); ++c) {
      r.push_back(cell_text(row[c]));
      width[c] = std::max(width[c], r.back().size());
    }
  }
  if (!t.title.empty()) out << t.title << "\n";
  auto line = [&](const std::vector<std::string>& cells) {
    for (std::size_t c = 0; c < cells.size(); ++c) {
      if (c) out << "  ";
      const std::size_t pad = width[c] - cells[c].size();
      // Left-align the first column (labels), right-align the rest (numbers).
      if (c == 0) {
        out << cells[c] << std::string(pad, ' ');
      } else {
        out << std::string(pad, ' ') << cells[c];
      }
    }
    out << "\n";
  };
  line(t.columns);
  std::size_t total = 0;
  for (auto w : width) total += w;
  out << std::string(total + 2 * (width.empty() ? 0 : width.size() - 1), '-') << "\n";
  for (const auto& r : text) line(r);
}

}  // namespace

void print_report(const api::Report& report, const std::string& format, std::ostream& out) {
  if (format == "json") {
    out << report.document.dump(2) << "\n";
    return;
  }
  if (format == "csv") {
    for (std::size_t i = 0; i < report.tables.size(); ++i) {
      const auto& t = report.tables[i];
      if (i) out << "\n";
      if (report.tables.size() > 1) out << "# " << t.title << "\n";
      for (std::size_t c = 0; c < t.columns.size(); ++c) {
        out << (c ? "," : "") << csv_escape(t.columns[c]);
      }
      out << "\n";
      for (const auto& row : t.rows) {
        for (std::size_t c = 0; c < row.size(); ++c) {
          out << (c ? "," : "")
              << csv_escape(row[c].is_string() ? row[c].get<std::string>() : row[c].dump());
        }
        out << "\n";
      }
    }
    return;
  }
  for (std::size_t i = 0; i < report.tables.size(); ++i) {
    if (i) out << "\n";
    print_table(report.tables[i], out);
  }
  for (const auto& n : report.notes) out << n << "\n";
}

}  // namespace pitwall::cli
