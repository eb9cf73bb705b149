#include "strider/motion/default_humanoid.h"

#include <stdexcept>

#include "strider/motion/humanoid_xml.h"
#include "little_humanoid_xml.h"

namespace strider::motion {

std::string_view little_humanoid_xml() { return embedded_little_humanoid_xml; }

SharedSkeleton little_humanoid() {
  static const SharedSkeleton skeleton = [] {
    auto raw = read_humanoid_xml(little_humanoid_xml(), "models/little.xml", FileFrame::little());
    if (!raw) throw std::logic_error("embedded Little humanoid: " + raw.error().message);
    auto built = Skeleton::build(raw.value());
    if (!built) throw std::logic_error("embedded Little humanoid: " + built.error().message);
    return std::make_shared<const Skeleton>(std::move(built).value());
  }();
  return skeleton;
}

}  // namespace strider::motion
