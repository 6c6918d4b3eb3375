#pragma once
// What an engine::InputError names: the tests of bad input check the field (and limit) of the
// first problem a call reports.
#include <functional>
#include <string>

#include "engine/model/error.hpp"

namespace pitwall::testing {

// The field of the first problem `f` throws as engine::InputError, or "no error" when it
// returns; `limit` and `message`, when given, receive that problem's limit and message.
inline std::string field_of(const std::function<void()>& f, std::string* limit = nullptr,
                            std::string* message = nullptr) {
  try {
    f();
  } catch (const engine::InputError& e) {
    if (limit != nullptr) *limit = e.problems().front().limit;
    if (message != nullptr) *message = e.problems().front().message;
    return e.problems().front().field;
  }
  return "no error";
}

}  // namespace pitwall::testing
