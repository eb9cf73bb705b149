#pragma once
// The "Little" humanoid of the thesis (models/little.xml), built into the library so that nothing
// needs a file to start.

#include <string_view>

#include "strider/motion/skeleton.h"

namespace strider::motion {

// The text of models/little.xml, in FileFrame::little().
std::string_view little_humanoid_xml();

// The Little humanoid, read and built once; shared by every caller.
SharedSkeleton little_humanoid();

}  // namespace strider::motion
