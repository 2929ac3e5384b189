#pragma once
// Values given on a tool's command line, parsed with errors that name the option.
#include <string>

#include "geom/polyhedron.h"

namespace dda {

/// "x,y,z" -> Vec3; InputError "<what>: ..." when it is not three finite numbers.
Vec3 parse_vec3_option(const std::string& text, const std::string& what);

}  // namespace dda
