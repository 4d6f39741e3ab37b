// The message of the exception of a given type that a call throws: what the bad-input tests compare
// with the expected file, key and value.
#pragma once

#include <string>

namespace quicksand::test {

// Runs f and returns the message of the exception of type E it throws ("" if none).
template <class E, class F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "";
}

}  // namespace quicksand::test
