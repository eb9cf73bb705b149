// server.info and the humanoid.* operations: what the service knows, and loading and unloading humanoids.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <system_error>

#include "fault.h"
#include "motion_fields.h"
#include "operations.h"
#include "strider/motion/bvh.h"
#include "strider/motion/clip.h"
#include "strider/motion/foot.h"
#include "strider/motion/humanoid_file.h"
#include "strider/motion/humanoid_xml.h"

namespace strider::protocol {
namespace {

using motion::SharedSkeleton;
using motion::Skeleton;

constexpr std::size_t max_name_bytes = 64;

Json limits_json(const Limits& limits) {
  return {{"max_message_bytes", limits.max_message_bytes},
          {"max_request_depth", limits.max_request_depth},
          {"max_object_members", limits.max_object_members},
          {"max_request_values", limits.max_request_values},
          {"max_humanoid_xml_bytes", limits.max_humanoid_xml_bytes},
          {"max_humanoids", limits.max_humanoids},
          {"max_batch", limits.max_batch},
          {"max_frames_per_sample", limits.max_frames_per_sample},
          {"max_fps", limits.max_fps},
          {"max_seconds", limits.max_seconds},
          {"max_connections", limits.max_connections},
          {"idle_timeout_seconds", limits.idle_timeout_seconds},
          {"max_streams_per_connection", limits.max_streams_per_connection},
          {"max_characters_per_stream", limits.max_characters_per_stream},
          {"max_gait_changes", limits.max_gait_changes},
          {"max_queued_bytes", limits.max_queued_bytes},
          {"slow_reader_seconds", limits.slow_reader_seconds},
          {"max_memory_bytes", limits.max_memory_bytes},
          {"header_timeout_seconds", limits.header_timeout_seconds}};
}

// FNV-1a, 64 bits, over a humanoid's content byte by byte.
class ContentHash {
 public:
  void bytes(const void* data, std::size_t size) {
    for (const auto byte : std::span(static_cast<const unsigned char*>(data), size)) {
      hash_ = (hash_ ^ byte) * 0x100000001b3u;
    }
  }
  void text(std::string_view text) {
    bytes(text.data(), text.size());
    bytes("", 1);  // the end of the text, so that "ab","c" and "a","bc" differ
  }
  template <class Value>
  void value(const Value& value) {
    bytes(&value, sizeof value);
  }
  std::string hex() const {
    char digits[17];
    std::snprintf(digits, sizeof digits, "%016llx", static_cast<unsigned long long>(hash_));
    return digits;
  }

 private:
  std::uint64_t hash_ = 0xcbf29ce484222325u;
};

// What makes a humanoid move as it does: its joints (names, parents, rest centres, limits) and
// sites. The same file loaded on any server of this version has the same identity.
std::string identity_of(const Skeleton& skeleton) {
  ContentHash hash;
  for (std::size_t i = 0; i < skeleton.joint_count(); ++i) {
    hash.text(skeleton.joint_names()[i]);
    hash.value(skeleton.parents()[i]);
    const glm::dvec3& centre = skeleton.rest_centres()[i];
    for (int axis = 0; axis < 3; ++axis) hash.value(centre[axis]);
    for (const auto& range : skeleton.limits()[i].per_axis) {
      hash.value(range.has_value());
      if (range) {
        hash.value(range->lower);
        hash.value(range->upper);
      }
    }
  }
  for (const motion::Site& site : skeleton.sites()) {
    hash.text(site.name);
    hash.value(site.joint);
    for (int axis = 0; axis < 3; ++axis) hash.value(site.offset_local[axis]);
  }
  return hash.hex();
}

Json summary_of(const std::string& name, const Skeleton& skeleton) {
  return {{"name", name}, {"joints", skeleton.joint_count()}, {"height", skeleton.body_height()},
          {"identity", identity_of(skeleton)}};
}

Json axis_limits_json(const motion::JointLimits& limits) {
  Json axes = Json::object();
  for (int axis = 0; axis < 3; ++axis) {
    if (const auto& range = limits.per_axis[axis]) axes[std::string(1, "xyz"[axis])] = {range->lower, range->upper};
  }
  return axes;
}

Json joints_json(const Skeleton& skeleton) {
  Json joints = Json::array();
  for (std::size_t i = 0; i < skeleton.joint_count(); ++i) {
    const int parent = skeleton.parents()[i];
    joints.push_back({{"name", skeleton.joint_names()[i]},
                      {"parent", parent == motion::no_parent ? Json() : Json(skeleton.joint_names()[parent])},
                      {"centre", json_of(skeleton.rest_centres()[i])},
                      {"limits", axis_limits_json(skeleton.limits()[i])}});
  }
  return joints;
}

Json interval_json(const motion::detail::AngleInterval& interval) {
  Json pair = Json::array();
  pair.push_back(interval.lower + 0.0);  // + 0.0: no "-0.0" on the wire
  pair.push_back(interval.upper + 0.0);
  return pair;
}

// Each Euler angle's range as the IK solver reads it, null for any angle; null for a joint without limits.
Json euler_box_json(const motion::detail::EulerBox& box, const motion::JointLimits& limits) {
  if (!limits.any()) return nullptr;
  Json axes = Json::object();
  for (int axis = 0; axis < 3; ++axis) {
    const auto& interval = box.angles[static_cast<std::size_t>(axis)];
    axes[std::string(1, static_cast<char>('x' + axis))] = interval.whole ? Json() : interval_json(interval);
  }
  return axes;
}

// A limb as ik.solve works it: joints, hinge, segments, reach, and limits as the solver reads them.
Json chain_json(const motion::LimbChain& chain) {
  const auto names = chain.skeleton().joint_names();
  Json hinges = Json::array();
  for (const auto& interval : chain.hinge_ranges()) hinges.push_back(interval_json(interval));
  Json limits = Json::object();
  const auto& joint_limits = chain.skeleton().limits();
  limits["root"] = euler_box_json(chain.root_limits(), joint_limits[chain.root_joint()]);
  limits["hinge"] = std::move(hinges);
  limits["end"] = euler_box_json(chain.end_limits(), joint_limits[chain.end_joint()]);
  Json result = Json::object();
  result["joints"] = {names[chain.root_joint()], names[chain.middle_joint()], names[chain.end_joint()]};
  result["hinge_axis"] = json_of(chain.hinge_axis());
  result["segments"] = {chain.upper_length(), chain.lower_length()};
  result["reach"] = {chain.min_reach(), chain.max_reach()};
  result["limits"] = std::move(limits);
  return result;
}

// The limbs the skeleton has, by the library's naming rules.
Json chains_json(const SharedSkeleton& skeleton) {
  Json chains = Json::object();
  for (const auto& [name, limb] : limb_names) {
    const auto chain = motion::LimbChain::build(skeleton, limb);
    if (chain) chains[name] = chain_json(chain.value());
  }
  return chains;
}

// Where each foot touches the ground (foot.h), for the feet the skeleton has.
Json feet_json(const Skeleton& skeleton) {
  Json feet = Json::object();
  const auto site_name = [&skeleton](const std::optional<int>& site) {
    return site ? Json(skeleton.sites()[static_cast<std::size_t>(*site)].name) : Json(nullptr);
  };
  for (const auto& [name, side] : {std::pair{"left", motion::FootSide::left}, std::pair{"right", motion::FootSide::right}}) {
    const auto foot = motion::foot_points(skeleton, side);
    if (!foot) continue;
    const motion::FootPoints& points = foot.value();
    feet[name] = {{"ankle", skeleton.joint_names()[static_cast<std::size_t>(points.ankle)]},
                  {"heel", json_of(points.heel)},
                  {"ball", json_of(points.ball)},
                  {"heel_site", site_name(points.heel_site)},
                  {"ball_site", site_name(points.ball_site)}};
  }
  return feet;
}

// Equal strings, compared in a time that does not tell where they differ.
bool same_secret(std::string_view given, std::string_view secret) {
  unsigned difference = given.size() == secret.size() ? 0u : 1u;
  for (std::size_t i = 0; i < std::min(given.size(), secret.size()); ++i) {
    difference |= static_cast<unsigned>(given[i] ^ secret[i]);
  }
  return difference == 0;
}

void authorize(const Object& request, const ServiceOptions& options) {
  const auto token = request.optional("token");
  const std::string* given = token ? &token->string() : nullptr;  // a string, even where none is needed
  if (!options.token) return;
  if (!given) fail(ErrorCode::unauthorized, "this operation needs the server's token");
  if (!same_secret(*given, *options.token)) fail(ErrorCode::unauthorized, "wrong token");
}

std::string new_name_of(const Field& field) {
  const std::string& name = field.string();
  const bool plain = std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' ||
           c == '.';
  });
  if (name.empty() || name.size() > max_name_bytes || !plain) {
    field.reject(joined("expected a name of 1 to ", std::to_string(max_name_bytes), " letters, digits, '_', '-' or '.'"));
  }
  return name;
}

motion::SignedAxis axis_of(const Field& field) {
  motion::SignedAxis axis{};
  if (!motion::parse_signed_axis(field.string(), axis)) field.reject("expected an axis: +x, -x, +y, -y, +z or -z");
  return axis;
}

motion::FileFrame file_frame_of(const std::optional<Field>& field) {
  motion::FileFrame frame = motion::FileFrame::hanim();
  if (!field) return frame;
  const Object fields = field->object({"up", "forward", "scale"});
  if (const auto up = fields.optional("up")) frame.up = axis_of(*up);
  if (const auto forward = fields.optional("forward")) frame.forward = axis_of(*forward);
  if (const auto scale = fields.optional("scale")) {
    frame.scale = scale->number();
    if (!(frame.scale > 0.0)) scale->reject("expected a scale above 0");
  }
  if (!motion::is_valid(frame)) field->reject("up and forward must be perpendicular");
  return frame;
}

void check_xml_size(std::size_t bytes, const Limits& limits) {
  if (bytes > limits.max_humanoid_xml_bytes) {
    fail(ErrorCode::limit_exceeded, joined("the humanoid XML has more than max_humanoid_xml_bytes (",
                                           std::to_string(limits.max_humanoid_xml_bytes), ")"));
  }
}

// The text of a file in the models directory, named by a bare file name.
std::string model_file_text(const Field& field, const ServiceOptions& options) {
  const std::string& name = field.string();
  const std::filesystem::path path(name);
  if (name.empty() || name.find_first_of(std::string_view("/\\\0", 3)) != std::string::npos ||
      name.find("..") != std::string::npos || path.has_root_path()) {
    field.reject("expected a bare file name in the models directory: no '/', '\\' or \"..\"");
  }
  if (!options.models_directory) field.not_found("this server has no models directory");
  const std::filesystem::path file = *options.models_directory / path;
  std::error_code error;
  if (!std::filesystem::is_regular_file(file, error)) {
    field.not_found(joined("no model file ", quote(name)));
  }
  const auto size = std::filesystem::file_size(file, error);
  if (error) field.not_found(joined("cannot read the model file ", quote(name)));
  check_xml_size(size, options.limits);
  std::ifstream in(file, std::ios::binary);
  std::string text(size, '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  if (!in) field.not_found(joined("cannot read the model file ", quote(name)));
  return text;
}

// The humanoid of a file's text, of either kind humanoid_file.h reads; a defect in it is blamed on
// `field`, the request's "xml" or "file".
SharedSkeleton skeleton_of(std::string_view xml, std::string_view source, const Field& field,
                           const motion::FileFrame& frame) {
  const auto raw = motion::read_humanoid_text(xml, source, frame);
  if (!raw) {
    if (raw.error().kind == motion::ModelErrorKind::too_large) fail(ErrorCode::limit_exceeded, raw.error().message);
    field.reject(raw.error().message);
  }
  auto skeleton = Skeleton::build(raw.value());
  if (!skeleton) field.reject(skeleton.error().message);
  return std::make_shared<const Skeleton>(std::move(skeleton).value());
}

struct LoadedHumanoid {
  SharedSkeleton skeleton;
  std::shared_ptr<const motion::Clip> clip;  // a BVH file's frames
};

// The humanoid and clip of BVH text, its frames from `first_frame` on; defects blamed on `field`.
LoadedHumanoid bvh_humanoid_of(std::string_view text, std::string_view source, const Field& field,
                               const motion::FileFrame& frame, const Object& fields) {
  const auto animation = motion::read_bvh(text, source);
  if (!animation) field.reject(animation.error().message);
  auto humanoid = motion::humanoid_from_bvh(animation.value(), source, frame);
  if (!humanoid) field.reject(humanoid.error().message);
  motion::BvhClipFrames& frames = humanoid.value().frames;
  if (const auto first = fields.optional("first_frame")) {
    const double index = first->number();
    if (!(index >= 0 && index < static_cast<double>(frames.frame_count()) && index == std::floor(index))) {
      first->reject(joined("expected a frame index from 0 to ", std::to_string(frames.frame_count() - 1)));
    }
    frames.start_at(static_cast<std::size_t>(index));
  }
  auto skeleton = Skeleton::build(humanoid.value().humanoid);
  if (!skeleton) field.reject(skeleton.error().message);
  auto shared = std::make_shared<const Skeleton>(std::move(skeleton).value());
  auto clip = motion::Clip::build(shared, frames);
  if (!clip) field.reject(clip.error());
  return {shared, std::make_shared<const motion::Clip>(std::move(clip).value())};
}

// The humanoid of a request's "xml", "bvh" or "file" (a model file of any kind, told by its content).
LoadedHumanoid loaded_humanoid_of(const Object& fields, const ServiceOptions& options) {
  const motion::FileFrame frame = file_frame_of(fields.optional("frame"));
  const auto xml = fields.optional("xml");
  const auto bvh = fields.optional("bvh");
  const auto file = fields.optional("file");
  if (static_cast<int>(xml.has_value()) + static_cast<int>(bvh.has_value()) + static_cast<int>(file.has_value()) > 1) {
    (file ? *file : *bvh).reject("give one of \"xml\", \"bvh\" and \"file\"");
  }
  LoadedHumanoid loaded;
  if (xml) {
    check_xml_size(xml->string().size(), options.limits);
    if (motion::is_bvh_text(xml->string())) xml->reject("BVH text goes in \"bvh\", which loads its frames as a clip too");
    loaded.skeleton = skeleton_of(xml->string(), "xml", *xml, frame);
  } else if (bvh) {
    check_xml_size(bvh->string().size(), options.limits);
    loaded = bvh_humanoid_of(bvh->string(), "bvh", *bvh, frame, fields);
  } else if (file) {
    const std::string text = model_file_text(*file, options);
    if (motion::is_bvh_text(text)) return bvh_humanoid_of(text, file->string(), *file, frame, fields);
    loaded.skeleton = skeleton_of(text, file->string(), *file, frame);
  } else {
    throw Fault{ErrorCode::bad_request, "missing field \"xml\" (or \"bvh\" or \"file\")", "$.xml"};
  }
  if (!loaded.clip) fields.forbid({"first_frame"}, "is only for a BVH file");
  return loaded;
}

Json clip_json(const motion::Clip& clip) {
  return {{"frames", clip.frame_count()}, {"frame_time", clip.frame_time()}, {"duration", clip.duration()}};
}

}  // namespace

Json server_info(const Field& request, Context& context) {
  operation_fields(request, {});
  Json names = Json::array();
  for (const auto& entry : context.humanoids.list()) names.push_back(entry.name);
  return {{"protocol", 1}, {"version", STRIDER_VERSION}, {"limits", limits_json(context.options.limits)},
          {"humanoids", std::move(names)}};
}

Json humanoid_list(const Field& request, Context& context) {
  operation_fields(request, {});
  Json humanoids = Json::array();
  for (const auto& entry : context.humanoids.list()) humanoids.push_back(summary_of(entry.name, *entry.skeleton));
  return {{"humanoids", std::move(humanoids)}};
}

Json humanoid_describe(const Field& request, Context& context) {
  const Object fields = operation_fields(request, {"humanoid"});
  const SharedSkeleton skeleton = humanoid_of(fields, context.humanoids);
  return {{"name", fields.required("humanoid").string()},
          {"identity", identity_of(*skeleton)},
          {"author", skeleton->author()},
          {"height", skeleton->body_height()},
          {"centre", json_of(skeleton->centre())},
          {"joints", joints_json(*skeleton)},
          {"chains", chains_json(skeleton)},
          {"feet", feet_json(*skeleton)}};
}

Json humanoid_load(const Field& request, Context& context) {
  const Object fields = operation_fields(request, {"name", "xml", "bvh", "file", "frame", "first_frame", "token"});
  authorize(fields, context.options);
  const std::string name = new_name_of(fields.required("name"));
  const LoadedHumanoid loaded = loaded_humanoid_of(fields, context.options);
  switch (context.humanoids.load(name, loaded.skeleton, loaded.clip)) {
    case LoadOutcome::loaded: break;
    case LoadOutcome::name_taken: fields.required("name").reject("a humanoid of this name is loaded already");
    case LoadOutcome::full:
      fail(ErrorCode::limit_exceeded, joined("max_humanoids (", std::to_string(context.options.limits.max_humanoids),
                                             ") humanoids are loaded already"));
  }
  Json summary = summary_of(name, *loaded.skeleton);
  if (loaded.clip) summary["clip"] = clip_json(*loaded.clip);
  return summary;
}

Json humanoid_unload(const Field& request, Context& context) {
  const Object fields = operation_fields(request, {"humanoid", "token"});
  authorize(fields, context.options);
  const Field humanoid = fields.required("humanoid");
  const std::string& name = humanoid.string();
  if (!context.humanoids.unload(name)) humanoid.not_found(joined("no humanoid named ", quote(name)));
  return {{"unloaded", name}};
}

}  // namespace strider::protocol
