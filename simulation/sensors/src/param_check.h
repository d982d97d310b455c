// Validation of sensor model parameters, shared by the models of this library (internal).
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace felis::sim::internal {

// Throws std::invalid_argument("<component>: <param>: expected <expected>, got <value>").
inline void require_param(const char* component, bool ok, const char* param, const std::string& expected,
                          double value) {
  if (ok) return;
  std::ostringstream s;
  s << component << ": " << param << ": expected " << expected << ", got " << value;
  throw std::invalid_argument(s.str());
}

}  // namespace felis::sim::internal
