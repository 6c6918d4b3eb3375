#pragma once
// Markdown for the generated documentation pages (docs/validation*.md).
#include <string>
#include <vector>

namespace pitwall::api {

// A pipe table: the first column left-aligned (labels), the others right-aligned (numbers); a
// '|' inside a cell is escaped.
std::string md_table(const std::vector<std::string>& head,
                     const std::vector<std::vector<std::string>>& rows);

}  // namespace pitwall::api
