#pragma once
#include <cstddef>
#include <ostream>
#include <string>

#include "api/report.hpp"
#include "cli/args.hpp"

namespace pitwall::cli {

// How a report is printed: the flags every command takes (cli/args.cpp, kCommonFlags).
struct OutputOptions {
  std::string format = "table";  // table | json | csv
  std::string table;             // --table: one table by its name; empty: all (csv: the main one)
  bool wide = false;             // --wide: every column, however wide the table
};
OutputOptions output_options(const Args& args);

// The width a table keeps to unless --wide is given (docs/architecture.md, "CLI output").
inline constexpr std::size_t kTableWidth = 120;

// Prints a report as
// - "table": each table in aligned columns within kTableWidth (the table's brief columns, then
//   as many as fit; a line names how many more --wide shows), numbers at the precision of their
//   unit and solver noise as 0, then the notes;
// - "json": the document, unchanged;
// - "csv": one table, the report's main one (the first) or --table's, as a header row and one
//   row per line, missing values as empty cells, full precision, nothing else.
// An unknown --table is an InputError listing the report's table names.
void print_report(const api::Report& report, const OutputOptions& options, std::ostream& out);

// "0h04m41s" for progress lines' elapsed times and ETAs; "-" when unknown (not finite or <= 0).
std::string clock_text(double seconds);

}  // namespace pitwall::cli
