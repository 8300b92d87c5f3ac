#include "gapf/mapping/config.hpp"

#include "gapf/mapping/params.hpp"

namespace gapf::mapping {

void validate(const MappingConfig& c) { checkParams(c, "mapping config"); }

}  // namespace gapf::mapping
