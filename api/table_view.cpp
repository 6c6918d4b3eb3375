#include "api/table_view.hpp"

#include <utility>

namespace pitwall::api {
namespace {

using nlohmann::json;

std::string with_index(std::string pointer, std::size_t row) {
  const std::string placeholder = "{i}";
  const std::string index = std::to_string(row);
  for (std::size_t at = pointer.find(placeholder); at != std::string::npos;
       at = pointer.find(placeholder, at + index.size()))
    pointer.replace(at, placeholder.size(), index);
  return pointer;
}

}  // namespace

Cell at(std::string pointer) {
  return Cell{std::move(pointer), nullptr};
}
Cell text(json literal) {
  return Cell{"", std::move(literal)};
}

json cell_value(const json& document, const Cell& cell, std::size_t row) {
  if (cell.pointer.empty()) return cell.literal;
  // The pointers are the presenter's own constants; a malformed one is a programming error and
  // throws json::parse_error from the constructor.
  const json::json_pointer pointer(with_index(cell.pointer, row));
  return document.contains(pointer) ? document.at(pointer) : json();
}

Table per_row_view(std::string title, const json& document, std::size_t rows,
                   const std::vector<Column>& columns) {
  Table table{std::move(title), {}, {}};
  table.columns.reserve(columns.size());
  for (const Column& c : columns) table.columns.push_back(c.name);
  table.rows.reserve(rows);
  for (std::size_t r = 0; r < rows; ++r) {
    std::vector<json> row;
    row.reserve(columns.size());
    for (const Column& c : columns) row.push_back(cell_value(document, c.cell, r));
    table.rows.push_back(std::move(row));
  }
  return table;
}

Table array_view(std::string title, const json& document, const std::string& array_pointer,
                 const std::vector<Column>& columns) {
  const json::json_pointer pointer(array_pointer);
  const std::size_t rows = document.contains(pointer) && document.at(pointer).is_array()
                               ? document.at(pointer).size()
                               : 0;
  return per_row_view(std::move(title), document, rows, columns);
}

Table rows_view(std::string title, const json& document, std::vector<std::string> columns,
                const std::vector<std::vector<Cell>>& rows) {
  Table table{std::move(title), std::move(columns), {}};
  table.rows.reserve(rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    std::vector<json> row;
    row.reserve(rows[r].size());
    for (const Cell& c : rows[r]) row.push_back(cell_value(document, c, r));
    table.rows.push_back(std::move(row));
  }
  return table;
}

}  // namespace pitwall::api
