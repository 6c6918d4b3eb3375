#pragma once
// Tables as views of a report's document (api/report.hpp): every cell is read from the document
// by a JSON pointer, so a table shows exactly what the JSON answer says and the two cannot
// disagree. A presenter builds the document from a use case's typed result once, then lists the
// tables as columns of pointers.
#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/report.hpp"

namespace pitwall::api {

// A cell: the value at a JSON pointer of the document, or a literal (labels, units, notes).
struct Cell {
  std::string pointer;     // RFC 6901, e.g. "/optimal/laps/{i}/fuel_mj"; empty for a literal
  nlohmann::json literal;  // used when pointer is empty
};
// The value at `pointer`; "{i}" in it stands for the row index of a per-row table.
Cell at(std::string pointer);
Cell text(nlohmann::json literal);

struct Column {
  std::string name;  // the header, carrying its unit ("fuel_mj")
  Cell cell;
};

// One row per index 0..rows-1, each column's "{i}" replaced by the index. A pointer that does
// not resolve in the document gives null (e.g. a column of an optional part that is absent).
Table per_row_view(std::string title, const nlohmann::json& document, std::size_t rows,
                   const std::vector<Column>& columns);
// The rows of an array of the document, one per element: rows = size of the array at
// `array_pointer` (0 when it is absent or not an array).
Table array_view(std::string title, const nlohmann::json& document,
                 const std::string& array_pointer, const std::vector<Column>& columns);
// Rows given cell by cell (summaries: a label, then values), under the given headers.
Table rows_view(std::string title, const nlohmann::json& document, std::vector<std::string> columns,
                const std::vector<std::vector<Cell>>& rows);

// The value a cell shows in row `row` (null when its pointer does not resolve).
nlohmann::json cell_value(const nlohmann::json& document, const Cell& cell, std::size_t row);

}  // namespace pitwall::api
