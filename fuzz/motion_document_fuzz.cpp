// Motion documents read for the Little humanoid. A document that reads builds, samples valid poses
// and is written back to the same spec, as motion_document.h promises.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "finding.h"
#include "strider/documents/motion_document.h"
#include "strider/motion/default_humanoid.h"
#include "strider/motion/keyframed_motion.h"
#include "strider/motion/pose.h"

namespace {

using namespace strider::motion;
using strider::documents::read_motion_document;
using strider::documents::write_motion_document;

void check_samples(const KeyframedMotion& motion) {
  Pose pose(motion.skeleton());
  for (const double time : {0.0, motion.duration() / 2.0, motion.duration()}) {
    motion.sample(time, pose);
    if (const auto defect = validate_pose(motion.skeleton(), pose)) {
      strider::fuzz::finding("a motion that builds samples an invalid pose", *defect);
    }
  }
}

void check_round_trip(const KeyframedMotionSpec& spec, const Skeleton& skeleton) {
  const std::string written = write_motion_document(spec);
  const auto reread = read_motion_document(written, skeleton);
  if (!reread) strider::fuzz::finding("a written document does not read back", reread.error().path + ": " + reread.error().message);
  if (!(reread.value() == spec)) strider::fuzz::finding("a written document reads back as another spec", written);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const SharedSkeleton little = little_humanoid();
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto spec = read_motion_document(text, *little);
  if (!spec) return 0;
  check_round_trip(spec.value(), *little);
  auto motion = KeyframedMotion::build(little, spec.value());
  if (!motion) strider::fuzz::finding("a document that reads does not build", motion.error());
  check_samples(motion.value());
  return 0;
}
