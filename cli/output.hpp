#pragma once
#include <ostream>
#include <string>

#include "api/report.hpp"

namespace pitwall::cli {

// Prints a report as "table" (aligned columns), "json" (the document) or "csv" (each table,
// preceded by a "# title" line when there is more than one).
void print_report(const api::Report& report, const std::string& format, std::ostream& out);

}  // namespace pitwall::cli
