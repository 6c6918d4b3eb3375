#pragma once
// Shared by every Ipopt user (lap and race solvers): a journal that collects what Ipopt prints
// at warning level, and the count of errors in the derivative checker's report found there.
#include <IpJournalist.hpp>

#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace pitwall::engine {

class IpoptCaptureJournal : public Ipopt::Journal {
 public:
  explicit IpoptCaptureJournal(const char* name = "pitwall-capture")
      : Ipopt::Journal(name, Ipopt::J_WARNING) {}
  std::string text;

 protected:
  void PrintImpl(Ipopt::EJournalCategory, Ipopt::EJournalLevel, const char* str) override {
    text += str;
  }
  void PrintfImpl(Ipopt::EJournalCategory, Ipopt::EJournalLevel, const char* format,
                  va_list ap) override {
    char buffer[2048];
    std::vsnprintf(buffer, sizeof buffer, format, ap);
    text += buffer;
  }
  void FlushBufferImpl() override {}
};

// Errors the derivative checker reported in `text`: 0 when it found none, -1 when it did not run.
inline int count_derivative_errors(const std::string& text) {
  if (text.find("No errors detected by derivative checker") != std::string::npos) return 0;
  const std::string key = "Derivative checker detected";
  const auto pos = text.find(key);
  if (pos == std::string::npos) return -1;
  return std::atoi(text.c_str() + pos + key.size());
}

}  // namespace pitwall::engine
