#pragma once
// What a use case returns to a front end: one JSON document (the API's response body and the
// CLI's --format json output, keys carrying units) plus the tables a person reads (the CLI's
// table and CSV output). Both are built from the same result, so the formats cannot disagree.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace pitwall::api {

struct Table {
  std::string title;
  std::vector<std::string> columns;  // header names carry units, e.g. "v_mps"
  std::vector<std::vector<nlohmann::json>> rows;
  // A short, fixed name to choose the table by (the CLI's --table), e.g. "laps" or "summary".
  std::string name = {};
  // The columns a narrow display shows by default (the CLI's table within 120 characters; all
  // of them with --wide), in table order; empty: every column.
  std::vector<std::string> brief = {};
};

struct Report {
  nlohmann::json document;
  // The first table is the report's main one (what the CLI's --format csv writes by default).
  std::vector<Table> tables;
  std::vector<std::string> notes;  // files written, warnings; printed after the tables
};

}  // namespace pitwall::api
