// gait.sample, motion.sample, export.bvh and export.gltf: a walk's or a motion document's poses at
// evenly spaced times, as frames of JSON, as BVH text or as a glTF asset.

#include <cmath>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "clip_player.h"
#include "fault.h"
#include "motion_fields.h"
#include "operations.h"
#include "walk_fields.h"
#include "strider/documents/gltf.h"
#include "strider/documents/motion_document.h"
#include "strider/motion/bvh.h"
#include "strider/motion/clip.h"
#include "strider/motion/keyframed_motion.h"
#include "strider/motion/walk.h"

namespace strider::protocol {
namespace {

using motion::KeyframedMotion;
using motion::Pose;
using motion::SharedSkeleton;
using motion::Skeleton;
using motion::Walk;

// Frame counts are floor(span * fps) + 1; the slack keeps a span such as 0.3 - 0.1 s at 10 fps from
// losing its last frame to rounding.
constexpr double frame_slack = 1e-9;

// The sample times from, from + 1/fps, ..., `count` of them.
struct Times {
  double from = 0.0;
  double fps = 0.0;
  std::size_t count = 0;

  double at(std::size_t frame) const { return from + static_cast<double>(frame) / fps; }
};

std::string number_text(double value) { return Json(value).dump(); }

Times times_of(const Object& fields, double from, double span, const Limits& limits) {
  const double fps = fps_of(fields, limits);
  const double frames = std::floor(span * fps + frame_slack) + 1.0;
  if (frames > static_cast<double>(limits.max_frames_per_sample)) {
    fail(ErrorCode::limit_exceeded, joined(number_text(frames), " frames are more than max_frames_per_sample (",
                                           std::to_string(limits.max_frames_per_sample), ")"));
  }
  return {from, fps, static_cast<std::size_t>(frames)};
}

// The times from the fields "from" (default 0) to "to" at "fps"; "to" is required where it has no
// default (a walk), and defaults to the end where there is one (a clip).
Times span_times_of(const Object& fields, const Limits& limits, std::optional<double> default_to = std::nullopt) {
  const auto from_field = fields.optional("from");
  const double from = from_field ? time_of(*from_field, limits) : 0.0;
  const auto to_field = default_to ? fields.optional("to") : fields.required("to");
  const double to = to_field ? time_of(*to_field, limits) : *default_to;
  if (!(to >= from)) fields.required("to").reject("expected a time no earlier than \"from\"");
  return times_of(fields, from, to - from, limits);
}

// The motion of a document in the request; its defects are reported at their paths within it.
KeyframedMotion motion_of(const Field& document, const SharedSkeleton& skeleton, const Limits& limits) {
  if (!document.value().is_object()) document.reject(joined("expected a motion document, got ", described(document.value())));
  auto spec = documents::read_motion_document(document.value().dump(), *skeleton);
  if (!spec) {
    const std::string& path = spec.error().path;  // "$..." within the document
    throw Fault{ErrorCode::bad_request, spec.error().message, joined(document.path(), std::string_view(path).substr(1))};
  }
  if (spec.value().duration > limits.max_seconds) {
    fail(ErrorCode::limit_exceeded, joined(document.path(), ".duration: ", number_text(spec.value().duration),
                                           " s is longer than max_seconds (", number_text(limits.max_seconds), ")"));
  }
  auto motion = KeyframedMotion::build(skeleton, std::move(spec).value());
  if (!motion) document.reject(motion.error());
  return std::move(motion).value();
}

template <class Motion>
std::vector<Pose> poses_of(const Motion& motion, const Times& times) {
  std::vector<Pose> poses;
  poses.reserve(times.count);
  for (std::size_t frame = 0; frame < times.count; ++frame) {
    motion.sample(times.at(frame), poses.emplace_back(motion.skeleton()));
  }
  return poses;
}

Json joints_json(const Skeleton& skeleton) {
  Json names = Json::array();
  for (const std::string& name : skeleton.joint_names()) names.push_back(name);
  return names;
}

// Frames as sample_frame; with positions, a walk's frames carry its feet's contacts too.
Json frames_json(const Skeleton& skeleton, std::span<const Pose> poses, const Times& times, bool with_positions,
                 const Walk* walk = nullptr, std::span<const motion::FootContacts> contacts = {}) {
  Json frames = Json::array();
  motion::WorldPose world(skeleton);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    Json rotations = Json::array();
    for (const glm::dquat& rotation : poses[i].local_rotations) rotations.push_back(json_of(rotation));
    Json frame = {{"time", times.at(i)}, {"root", json_of(poses[i].root_translation)}, {"rotations", std::move(rotations)}};
    if (with_positions) {
      motion::forward_kinematics(skeleton, poses[i], world);
      Json positions = Json::array();
      for (const glm::dvec3& position : world.positions) positions.push_back(json_of(position));
      frame["positions"] = std::move(positions);
      if (walk) frame["contacts"] = contacts_json(frame_contacts({walk->foot(0), walk->foot(1)}, world, contacts[i]));
    }
    frames.push_back(std::move(frame));
  }
  return frames;
}

// The poses an export writes, a motion document's or a walk's, their frame rate, and which they are.
struct ExportFrames {
  std::vector<Pose> poses;
  double fps = 0.0;
  const char* source = "walk";  // "walk" or "motion"
};

ExportFrames export_frames_of(const Object& fields, const SharedSkeleton& skeleton, const Limits& limits) {
  if (const auto document = fields.optional("motion")) {
    fields.forbid({"gait", "from", "to", "from_standing", "stop_after", "path", "changes"}, "is for walks, not with \"motion\"");
    const KeyframedMotion motion = motion_of(*document, skeleton, limits);
    const Times times = times_of(fields, 0.0, motion.duration(), limits);
    return {poses_of(motion, times), times.fps, "motion"};
  }
  const Times times = span_times_of(fields, limits);
  return {poses_of(walk_of(skeleton, walk_spec_of(fields, *skeleton, limits), "$.gait"), times), times.fps, "walk"};
}

documents::GltfContainer container_of(const Object& fields) {
  const auto field = fields.optional("container");
  if (!field) return documents::GltfContainer::glb;
  const std::string& name = field->string();
  if (name == "glb") return documents::GltfContainer::glb;
  if (name == "gltf") return documents::GltfContainer::gltf;
  field->reject(joined("expected \"glb\" or \"gltf\", got ", quote(name)));
}

}  // namespace

Json gait_sample(const Field& request, Context& context) {
  const Object fields = operation_fields(request, {"humanoid", "gait", "from", "to", "fps", "from_standing", "stop_after",
                                                   "path", "changes", "positions"});
  const SharedSkeleton skeleton = humanoid_of(fields, context.humanoids);
  const Times times = span_times_of(fields, context.options.limits);
  const bool with_positions = fields.boolean_or("positions", false);
  const Walk walk = walk_of(skeleton, walk_spec_of(fields, *skeleton, context.options.limits), "$.gait");
  std::vector<Pose> poses;
  std::vector<motion::FootContacts> contacts(times.count);
  poses.reserve(times.count);
  for (std::size_t frame = 0; frame < times.count; ++frame) {
    walk.sample(times.at(frame), poses.emplace_back(*skeleton), contacts[frame]);
  }
  return {{"gait", gait_json(walk.gait())},
          {"joints", joints_json(*skeleton)},
          {"frames", frames_json(*skeleton, poses, times, with_positions, &walk, contacts)}};
}

// motion.sample of a clip: from "from" (default 0) to "to" (default the clip's end), looped or not.
Json clip_sample(const Object& fields, const SharedSkeleton& skeleton, Context& context) {
  fields.forbid({"motion"}, "cannot come with \"clip\": give one of them");
  const Field clip_field = fields.required("clip");
  motion::ClipPlayer player = player_of(clip_of(clip_field, context.humanoids), skeleton, clip_field);
  const bool loop = fields.boolean_or("loop", false);
  const Times times = span_times_of(fields, context.options.limits, player.clip().duration());
  std::vector<Pose> poses;
  poses.reserve(times.count);
  for (std::size_t frame = 0; frame < times.count; ++frame) player.sample(times.at(frame), loop, poses.emplace_back(*skeleton));
  return {{"duration", player.clip().duration()},
          {"joints", joints_json(*skeleton)},
          {"frames", frames_json(*skeleton, poses, times, fields.boolean_or("positions", false))}};
}

Json motion_sample(const Field& request, Context& context) {
  const Object fields = operation_fields(request, {"humanoid", "motion", "clip", "from", "to", "loop", "fps", "positions"});
  const SharedSkeleton skeleton = humanoid_of(fields, context.humanoids);
  if (fields.optional("clip")) return clip_sample(fields, skeleton, context);
  fields.forbid({"from", "to", "loop"}, "is only for a clip");
  const bool with_positions = fields.boolean_or("positions", false);
  const KeyframedMotion motion = motion_of(fields.required("motion"), skeleton, context.options.limits);
  const Times times = times_of(fields, 0.0, motion.duration(), context.options.limits);
  const std::vector<Pose> poses = poses_of(motion, times);
  return {{"duration", motion.duration()},
          {"joints", joints_json(*skeleton)},
          {"frames", frames_json(*skeleton, poses, times, with_positions)}};
}

Json export_bvh(const Field& request, Context& context) {
  const Object fields = operation_fields(request, {"humanoid", "motion", "fps", "gait", "from", "to", "from_standing",
                                                   "stop_after", "path", "changes"});
  const SharedSkeleton skeleton = humanoid_of(fields, context.humanoids);
  const ExportFrames frames = export_frames_of(fields, skeleton, context.options.limits);
  try {
    return {{"bvh", motion::write_bvh(*skeleton, frames.poses, 1.0 / frames.fps)}, {"frames", frames.poses.size()}};
  } catch (const std::invalid_argument& error) {
    fields.required("humanoid").reject(error.what());  // a joint name BVH cannot hold
  }
}

Json export_gltf(const Field& request, Context& context) {
  const Object fields = operation_fields(request, {"humanoid", "motion", "fps", "gait", "from", "to", "from_standing",
                                                   "stop_after", "path", "changes", "container"});
  const SharedSkeleton skeleton = humanoid_of(fields, context.humanoids);
  const documents::GltfContainer container = container_of(fields);
  const ExportFrames frames = export_frames_of(fields, skeleton, context.options.limits);
  std::string asset;
  try {
    asset = documents::write_gltf(*skeleton, frames.poses, 1.0 / frames.fps,
                                  {.container = container, .animation_name = frames.source});
  } catch (const std::invalid_argument& error) {
    fields.required("humanoid").reject(error.what());  // a joint name that is not UTF-8
  }
  if (container == documents::GltfContainer::gltf) {
    return {{"container", "gltf"}, {"frames", frames.poses.size()}, {"gltf", std::move(asset)}};
  }
  return {{"container", "glb"}, {"encoding", "base64"}, {"frames", frames.poses.size()}, {"gltf", documents::base64_of(asset)}};
}

}  // namespace strider::protocol
