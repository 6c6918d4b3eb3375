#pragma once
// A minimal XML well-formedness check for the SVG tests (no XML library in the build): one root
// element, matching start and end tags, quoted attributes, known entities, and only a prolog,
// comments and whitespace outside the root. Returns an empty string when well-formed, else what
// is wrong and where.
#include <cctype>
#include <string>
#include <vector>

namespace pitwall::test {

inline std::string xml_error(const std::string& s) {
  std::vector<std::string> stack;
  bool root_done = false;
  std::size_t i = 0;
  auto at = [&](std::size_t p) { return " at offset " + std::to_string(p); };
  auto is_name = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == ':' ||
           c == '.';
  };
  auto entity_ok = [&](std::size_t p) {
    for (const char* e : {"&amp;", "&lt;", "&gt;", "&quot;", "&apos;"}) {
      if (s.compare(p, std::string(e).size(), e) == 0) return true;
    }
    return s.compare(p, 2, "&#") == 0 && s.find(';', p) != std::string::npos;
  };
  while (i < s.size()) {
    if (s[i] != '<') {
      if (stack.empty() && !std::isspace(static_cast<unsigned char>(s[i])))
        return "text outside the root element" + at(i);
      if (s[i] == '&' && !entity_ok(i)) return "unknown entity" + at(i);
      ++i;
      continue;
    }
    if (s.compare(i, 5, "<?xml") == 0) {
      if (i != 0) return "XML declaration not at the start" + at(i);
      const auto e = s.find("?>", i);
      if (e == std::string::npos) return "unterminated declaration";
      i = e + 2;
      continue;
    }
    if (s.compare(i, 4, "<!--") == 0) {
      const auto e = s.find("-->", i);
      if (e == std::string::npos) return "unterminated comment" + at(i);
      i = e + 3;
      continue;
    }
    const bool closing = i + 1 < s.size() && s[i + 1] == '/';
    std::size_t p = i + (closing ? 2 : 1);
    const std::size_t name_start = p;
    while (p < s.size() && is_name(s[p])) ++p;
    const std::string name = s.substr(name_start, p - name_start);
    if (name.empty()) return "tag without a name" + at(i);
    if (closing) {
      while (p < s.size() && std::isspace(static_cast<unsigned char>(s[p]))) ++p;
      if (p >= s.size() || s[p] != '>') return "malformed end tag" + at(i);
      if (stack.empty() || stack.back() != name) return "unmatched </" + name + ">" + at(i);
      stack.pop_back();
      if (stack.empty()) root_done = true;
      i = p + 1;
      continue;
    }
    if (stack.empty() && root_done) return "second root element <" + name + ">" + at(i);
    bool self_closing = false;
    while (true) {
      while (p < s.size() && std::isspace(static_cast<unsigned char>(s[p]))) ++p;
      if (p >= s.size()) return "unterminated tag <" + name + ">";
      if (s[p] == '>') break;
      if (s.compare(p, 2, "/>") == 0) {
        self_closing = true;
        ++p;
        break;
      }
      const std::size_t a = p;
      while (p < s.size() && is_name(s[p])) ++p;
      if (p == a) return "bad attribute in <" + name + ">" + at(p);
      if (p >= s.size() || s[p] != '=') return "attribute without value in <" + name + ">" + at(p);
      ++p;
      if (p >= s.size() || (s[p] != '"' && s[p] != '\'')) return "unquoted attribute" + at(p);
      const char q = s[p];
      const auto e = s.find(q, p + 1);
      if (e == std::string::npos) return "unterminated attribute" + at(p);
      for (std::size_t k = p + 1; k < e; ++k) {
        if (s[k] == '<') return "'<' in attribute" + at(k);
        if (s[k] == '&' && !entity_ok(k)) return "unknown entity in attribute" + at(k);
      }
      p = e + 1;
    }
    if (self_closing) {
      if (stack.empty()) root_done = true;
    } else {
      stack.push_back(name);
    }
    i = p + 1;
  }
  if (!stack.empty()) return "unclosed <" + stack.back() + ">";
  if (!root_done) return "no root element";
  return {};
}

}  // namespace pitwall::test
