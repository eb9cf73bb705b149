// Humanoid files of every kind (thesis XML, H-Anim X3D, BVH) read from text and built into
// skeletons. A skeleton that builds has a finite height and survives a write and read back.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "finding.h"
#include "strider/motion/humanoid_file.h"
#include "strider/motion/humanoid_xml.h"
#include "strider/motion/skeleton.h"

namespace {

using namespace strider::motion;

void check_round_trip(const Skeleton& skeleton) {
  const FileFrame frame = FileFrame::hanim();
  const auto reread = read_humanoid_xml(write_humanoid_xml(skeleton.to_raw(), frame), "written", frame);
  if (!reread) strider::fuzz::finding("a built skeleton's XML does not read back", reread.error().message);
  const auto rebuilt = Skeleton::build(reread.value());
  if (!rebuilt) strider::fuzz::finding("a built skeleton's XML does not build again", rebuilt.error().message);
  const auto before = skeleton.rest_centres();
  const auto after = rebuilt.value().rest_centres();
  if (!std::equal(before.begin(), before.end(), after.begin(), after.end())) {
    strider::fuzz::finding("a built skeleton's XML reads back with other joint centres");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto raw = read_humanoid_text(text, "fuzz", FileFrame::hanim());
  if (!raw) return 0;
  const auto skeleton = Skeleton::build(raw.value());
  if (!skeleton) return 0;
  if (!std::isfinite(skeleton.value().body_height())) strider::fuzz::finding("a built skeleton's height is not finite");
  check_round_trip(skeleton.value());
  return 0;
}
