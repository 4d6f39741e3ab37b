// Numbers in messages and logs: a few significant digits, as a reader wants them.
#pragma once

#include <sstream>
#include <string>

namespace quicksand {

inline std::string digits(double v, int precision = 3) {
  std::ostringstream s;
  s.precision(precision);
  s << v;
  return s.str();
}

}  // namespace quicksand
