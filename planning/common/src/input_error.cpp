#include "gapf/common/input_error.hpp"

#include <utility>

namespace gapf {

InputError::InputError(const std::string& problem) : std::runtime_error(problem), problem_(problem) {}

InputError::InputError(const std::string& problem, Where where)
    : std::runtime_error(compose(problem, where)), problem_(problem), where_(std::move(where)) {}

std::string InputError::compose(const std::string& problem, const Where& where) {
  std::string out;
  if (!where.file.empty()) {
    out += where.file;
    if (where.line > 0) out += ":" + std::to_string(where.line);
    out += ": ";
  }
  if (!where.field.empty()) out += where.field + ": ";
  return out + problem;
}

}  // namespace gapf
