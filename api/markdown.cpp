#include "api/markdown.hpp"

#include <sstream>

namespace pitwall::api {

std::string md_table(const std::vector<std::string>& head,
                     const std::vector<std::vector<std::string>>& rows) {
  std::ostringstream o;
  // A '|' inside a cell would end it.
  auto cell = [](const std::string& c) {
    std::string out;
    for (char ch : c) {
      if (ch == '|') out += '\\';
      out += ch;
    }
    return out;
  };
  o << "|";
  for (const auto& h : head) o << " " << cell(h) << " |";
  o << "\n|";
  for (std::size_t i = 0; i < head.size(); ++i) o << (i == 0 ? "---|" : "---:|");
  o << "\n";
  for (const auto& r : rows) {
    o << "|";
    for (const auto& c : r) o << " " << cell(c) << " |";
    o << "\n";
  }
  return o.str();
}

}  // namespace pitwall::api
