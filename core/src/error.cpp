#include "bml/core/error.hpp"

namespace bml {

std::string Location::str() const {
  std::string s = file.empty() ? std::string("<input>") : file;
  if (line > 0) {
    s += ":" + std::to_string(line);
    if (col > 0) s += ":" + std::to_string(col);
  }
  return s;
}

InputError::InputError(const Location& where, const std::string& what)
    : std::runtime_error(where.str() + ": " + what) {}

}  // namespace bml
