#include "strider/motion/clip.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <optional>
#include <span>
#include <stdexcept>
#include <utility>

#include <glm/geometric.hpp>

#include "strider/motion/foot.h"

namespace strider::motion {
namespace {

// ---- BVH files as humanoids ----

// CMU / MotionBuilder names and the H-Anim 1.1 joints they are (clip.h says why).
constexpr std::pair<std::string_view, std::string_view> hanim_names[] = {
    {"Hips", "HumanoidRoot"},
    {"LowerBack", "vl5"},
    {"Spine", "vt12"},
    {"Spine1", "vt1"},
    {"Neck", "vc7"},
    {"Neck1", "vc4"},
    {"Head", "skullbase"},
    {"LeftUpLeg", "l_hip"},
    {"LeftLeg", "l_knee"},
    {"LeftFoot", "l_ankle"},
    {"LeftToeBase", "l_metatarsal"},
    {"RightUpLeg", "r_hip"},
    {"RightLeg", "r_knee"},
    {"RightFoot", "r_ankle"},
    {"RightToeBase", "r_metatarsal"},
    {"LeftShoulder", "l_sternoclavicular"},
    {"LeftArm", "l_shoulder"},
    {"LeftForeArm", "l_elbow"},
    {"LeftHand", "l_wrist"},
    {"RightShoulder", "r_sternoclavicular"},
    {"RightArm", "r_shoulder"},
    {"RightForeArm", "r_elbow"},
    {"RightHand", "r_wrist"},
};

std::string hanim_name(const std::string& bvh_name) {
  for (const auto& [bvh, hanim] : hanim_names) {
    if (bvh == bvh_name) return std::string(hanim);
  }
  return bvh_name;
}

bool is_position(BvhChannel channel) { return static_cast<int>(channel) < 3; }
int axis_of(BvhChannel channel) { return static_cast<int>(channel) % 3; }

// The joint's rotation channels composed left to right, file frame.
glm::dquat channel_rotation(const BvhJoint& joint, std::span<const double> values) {
  glm::dquat rotation(1.0, 0.0, 0.0, 0.0);
  for (std::size_t c = 0; c < joint.channels.size(); ++c) {
    if (is_position(joint.channels[c])) continue;
    glm::dvec3 axis(0.0);
    axis[axis_of(joint.channels[c])] = 1.0;
    rotation = rotation * glm::angleAxis(values[joint.first_channel + c] * (std::numbers::pi / 180.0), axis);
  }
  return rotation;
}

// The root's position, file frame: its position channels in place of its OFFSET.
glm::dvec3 root_position(const BvhJoint& root, std::span<const double> values) {
  glm::dvec3 position = root.offset;
  for (std::size_t c = 0; c < root.channels.size(); ++c) {
    if (is_position(root.channels[c])) position[axis_of(root.channels[c])] = values[root.first_channel + c];
  }
  return position;
}

class HierarchyBuilder {
 public:
  HierarchyBuilder(const BvhAnimation& animation, const FileAxes& axes) : animation_(animation), axes_(axes) {
    children_.resize(animation.joints.size());
    for (std::size_t j = 1; j < animation.joints.size(); ++j) {
      children_[static_cast<std::size_t>(animation.joints[j].parent)].push_back(j);
    }
  }

  // Joint `j` and its descendants, `centre` its rest centre in the file frame.
  RawJoint joint(std::size_t j, const glm::dvec3& centre) const {
    const BvhJoint& bvh = animation_.joints[j];
    RawJoint raw;
    raw.name = hanim_name(bvh.name);
    raw.centre = axes_.position(centre);
    if (bvh.end_site) raw.sites.push_back({raw.name + "_end", axes_.position(centre + *bvh.end_site), {}});
    for (std::size_t child : children_[j]) raw.children.push_back(joint(child, centre + animation_.joints[child].offset));
    return raw;
  }

 private:
  const BvhAnimation& animation_;
  const FileAxes& axes_;
  std::vector<std::vector<std::size_t>> children_;
};

BvhClipFrames clip_frames(const BvhAnimation& animation, const FileAxes& axes) {
  BvhClipFrames frames;
  frames.frame_time = animation.frame_time;
  frames.root_translations.reserve(animation.frame_count);
  frames.rotations.reserve(animation.frame_count);
  const BvhJoint& root = animation.joints.front();
  for (std::size_t f = 0; f < animation.frame_count; ++f) {
    const std::span<const double> values = animation.frame(f);
    frames.root_translations.push_back(axes.position(root_position(root, values) - root.offset));
    std::vector<glm::dquat>& rotations = frames.rotations.emplace_back();
    rotations.reserve(animation.joints.size());
    for (const BvhJoint& joint : animation.joints) rotations.push_back(axes.rotation(channel_rotation(joint, values)));
  }
  return frames;
}

// ---- Retargeting ----

constexpr glm::dquat identity(1.0, 0.0, 0.0, 0.0);

bool is_below(const Skeleton& skeleton, int joint, int ancestor) {
  for (int j = skeleton.parents()[static_cast<std::size_t>(joint)]; j != no_parent;
       j = skeleton.parents()[static_cast<std::size_t>(j)]) {
    if (j == ancestor) return true;
  }
  return false;
}

// The shortest turn taking direction `from` onto direction `to`; both non-zero, not opposite.
glm::dquat shortest_arc(const glm::dvec3& from, const glm::dvec3& to) {
  const glm::dvec3 axis = glm::cross(from, to);
  const double along = glm::dot(from, to);
  if (axis == glm::dvec3(0.0) && along > 0.0) return identity;
  return glm::normalize(glm::dquat(along + glm::length(from) * glm::length(to), axis.x, axis.y, axis.z));
}

// Joints whose rest orientation means the same on every humanoid: facing +Z, upright, flat-footed.
bool keeps_rest_orientation(std::string_view name) {
  return name == "skullbase" || name == "l_ankle" || name == "r_ankle" || name == "l_talocrural" ||
         name == "r_talocrural";
}

struct Bone {
  glm::dvec3 target{0.0};
  glm::dvec3 source{0.0};
};

// The bone of target joint `joint` (mapped to source joint `mapped[joint]`) on both humanoids: to its
// first mapped joint below it that is below it in the source too, else to its first site the source
// joint has by the same name; nothing when neither has length on both.
std::optional<Bone> bone_of(const Skeleton& source, const Skeleton& target, std::span<const int> mapped, int joint) {
  const double tiny = 1e-9 * std::max(source.body_height(), target.body_height());
  const auto usable = [tiny](const Bone& bone) { return glm::length(bone.target) > tiny && glm::length(bone.source) > tiny; };
  const auto t = static_cast<std::size_t>(joint);
  const int s = mapped[t];
  for (std::size_t d = t + 1; d < target.joint_count() && is_below(target, static_cast<int>(d), joint); ++d) {
    if (mapped[d] == no_parent || !is_below(source, mapped[d], s)) continue;
    const Bone bone{target.rest_centres()[d] - target.rest_centres()[t],
                    source.rest_centres()[static_cast<std::size_t>(mapped[d])] - source.rest_centres()[static_cast<std::size_t>(s)]};
    if (usable(bone)) return bone;
  }
  for (const Site& site : target.sites()) {
    if (site.joint != joint) continue;
    for (const Site& other : source.sites()) {
      if (other.joint != s || other.name != site.name) continue;
      const Bone bone{site.offset_local, other.offset_local};
      if (usable(bone)) return bone;
    }
  }
  return std::nullopt;
}

// Hip to knee plus knee to ankle at rest, model units, where the skeleton has that leg.
std::optional<double> leg_length(const Skeleton& skeleton, std::string_view side) {
  const std::string prefix(side);
  const auto hip = skeleton.find_joint(prefix + "hip");
  const auto knee = skeleton.find_joint(prefix + "knee");
  auto ankle = skeleton.find_joint(prefix + "ankle");
  if (!ankle) ankle = skeleton.find_joint(prefix + "talocrural");
  if (!hip || !knee || !ankle) return std::nullopt;
  const auto centre = [&skeleton](int j) { return skeleton.rest_centres()[static_cast<std::size_t>(j)]; };
  return glm::length(centre(*knee) - centre(*hip)) + glm::length(centre(*ankle) - centre(*knee));
}

// Target legs / source legs over the legs both have, else the body heights' ratio.
double leg_ratio(const Skeleton& source, const Skeleton& target) {
  double source_legs = 0.0;
  double target_legs = 0.0;
  for (std::string_view side : {"l_", "r_"}) {
    const auto from = leg_length(source, side);
    const auto to = leg_length(target, side);
    if (!from || !to) continue;
    source_legs += *from;
    target_legs += *to;
  }
  if (source_legs > 0.0 && target_legs > 0.0) return target_legs / source_legs;
  return target.body_height() / source.body_height();
}

using Feet = std::array<FootPoints, 2>;

std::optional<Feet> feet_of(const Skeleton& skeleton) {
  auto left = foot_points(skeleton, FootSide::left);
  auto right = foot_points(skeleton, FootSide::right);
  if (!left || !right) return std::nullopt;
  return Feet{left.value(), right.value()};
}

// The lowest heel or ball of `feet`, or without feet the lowest joint centre: height, model units.
double lowest_foot_point(const WorldPose& world, const std::optional<Feet>& feet) {
  double lowest = std::numeric_limits<double>::infinity();
  if (!feet) {
    for (const glm::dvec3& position : world.positions) lowest = std::min(lowest, position.y);
    return lowest;
  }
  for (const FootPoints& foot : *feet) {
    const ContactPoints points = contact_points(foot, world);
    lowest = std::min({lowest, points.heel.y, points.ball.y});
  }
  return lowest;
}

}  // namespace

void BvhClipFrames::start_at(std::size_t first) {
  const auto dropped = static_cast<std::ptrdiff_t>(first);
  rotations.erase(rotations.begin(), rotations.begin() + dropped);
  root_translations.erase(root_translations.begin(), root_translations.begin() + dropped);
}

Result<BvhHumanoid, ModelError> humanoid_from_bvh(const BvhAnimation& animation, std::string_view source,
                                                  const FileFrame& frame) {
  const std::string label(source.empty() ? std::string_view("<input>") : source);
  if (!is_valid(frame)) {
    return ModelError{ModelErrorKind::bad_value, label + ": the file frame's up and forward axes must be "
                                                         "perpendicular and its scale finite and positive"};
  }
  if (animation.joints.empty()) return ModelError{ModelErrorKind::bad_structure, label + ": no joints"};
  for (std::size_t j = 1; j < animation.joints.size(); ++j) {
    const auto& channels = animation.joints[j].channels;
    if (std::any_of(channels.begin(), channels.end(), is_position)) {
      return ModelError{ModelErrorKind::bad_structure, label + ": joint \"" + animation.joints[j].name +
                                                           "\" has position channels; only the root may move"};
    }
  }
  const FileAxes axes = FileAxes::of(frame);
  BvhHumanoid result;
  result.humanoid.name = std::filesystem::path(label).stem().string();
  result.humanoid.source = label;
  result.humanoid.roots.push_back(HierarchyBuilder(animation, axes).joint(0, animation.joints.front().offset));
  result.frames = clip_frames(animation, axes);
  return result;
}

// ---- Clip ----

Result<Clip, std::string> Clip::build(SharedSkeleton skeleton, double frame_time, std::vector<Pose> frames) {
  if (!skeleton) return std::string("no skeleton");
  if (!(std::isfinite(frame_time) && frame_time > 0.0)) {
    return "the frame time must be finite and positive, got " + std::to_string(frame_time);
  }
  if (frames.empty()) return std::string("a clip needs at least one frame");
  for (std::size_t f = 0; f < frames.size(); ++f) {
    if (auto problem = validate_pose(*skeleton, frames[f])) return "frame " + std::to_string(f) + ": " + *problem;
  }
  Clip clip;
  clip.skeleton_ = std::move(skeleton);
  clip.frame_time_ = frame_time;
  clip.loop_travel_ = frames.back().root_translation - frames.front().root_translation;
  clip.loop_travel_.y = 0.0;
  clip.frames_ = std::move(frames);
  return clip;
}

Result<Clip, std::string> Clip::build(SharedSkeleton skeleton, const BvhClipFrames& frames) {
  if (!skeleton) return std::string("no skeleton");
  if (frames.root_translations.size() != frames.rotations.size()) {
    return "expected a root translation per frame: " + std::to_string(frames.rotations.size()) + " frames, " +
           std::to_string(frames.root_translations.size()) + " root translations";
  }
  std::vector<Pose> poses;
  poses.reserve(frames.rotations.size());
  for (std::size_t f = 0; f < frames.rotations.size(); ++f) {
    if (frames.rotations[f].size() != skeleton->joint_count()) {
      return "frame " + std::to_string(f) + ": expected " + std::to_string(skeleton->joint_count()) +
             " joint rotations, got " + std::to_string(frames.rotations[f].size());
    }
    Pose& pose = poses.emplace_back(*skeleton);
    pose.root_translation = frames.root_translations[f];
    pose.local_rotations = frames.rotations[f];
  }
  return build(std::move(skeleton), frames.frame_time, std::move(poses));
}

double Clip::duration() const { return static_cast<double>(frames_.size() - 1) * frame_time_; }

void Clip::sample(double time, bool loop, Pose& pose) const {
  if (pose.local_rotations.size() != skeleton_->joint_count()) {
    throw std::invalid_argument("Clip::sample: pose not sized for the skeleton (" +
                                std::to_string(skeleton_->joint_count()) + " joints)");
  }
  if (!std::isfinite(time)) throw std::invalid_argument("Clip::sample: time is not finite");
  const double last = static_cast<double>(frames_.size() - 1);
  const double length = duration();
  double loops = 0.0;
  if (loop && length > 0.0) {
    loops = std::floor(time / length);
    time -= loops * length;
  }
  interpolate(std::clamp(time / frame_time_, 0.0, last), pose);
  pose.root_translation += loops * loop_travel_;
}

void Clip::interpolate(double frame_position, Pose& pose) const {
  const double nearest = std::round(frame_position);
  if (std::abs(frame_position - nearest) <= clip_frame_snap) {
    const Pose& frame = frames_[static_cast<std::size_t>(nearest)];
    pose.root_translation = frame.root_translation;
    std::copy(frame.local_rotations.begin(), frame.local_rotations.end(), pose.local_rotations.begin());
    return;
  }
  const auto index = static_cast<std::size_t>(frame_position);
  const double t = frame_position - static_cast<double>(index);
  const Pose& from = frames_[index];
  const Pose& to = frames_[index + 1];
  pose.root_translation = from.root_translation + t * (to.root_translation - from.root_translation);
  for (std::size_t j = 0; j < pose.local_rotations.size(); ++j) {
    pose.local_rotations[j] = glm::slerp(from.local_rotations[j], to.local_rotations[j], t);
  }
}

// ---- Retarget ----

Result<Retarget, std::string> Retarget::build(SharedSkeleton source, SharedSkeleton target) {
  if (!source) return std::string("no source skeleton");
  const Pose rest(*source);
  return build(std::move(source), std::move(target), rest);
}

Result<Retarget, std::string> Retarget::build(SharedSkeleton source, SharedSkeleton target, const Pose& reference) {
  if (!source || !target) return std::string(source ? "no target skeleton" : "no source skeleton");
  const Skeleton& from = *source;
  const Skeleton& to = *target;
  if (auto problem = validate_pose(from, reference)) return "the reference pose: " + *problem;
  if (from.joint_names()[0] != to.joint_names()[0]) {
    return "the target's root \"" + to.joint_names()[0] + "\" is not the source's root \"" + from.joint_names()[0] + "\"";
  }
  std::vector<int> mapped(to.joint_count());
  for (std::size_t j = 0; j < to.joint_count(); ++j) mapped[j] = from.find_joint(to.joint_names()[j]).value_or(no_parent);
  const auto matched = static_cast<std::size_t>(std::count_if(mapped.begin(), mapped.end(), [](int s) { return s != no_parent; }));
  if (matched < min_retarget_joints) {
    return "only " + std::to_string(matched) + " joints of \"" + to.name() + "\" have a joint of the same name in \"" +
           from.name() + "\"; a retarget needs " + std::to_string(min_retarget_joints);
  }
  Retarget retarget;
  retarget.source_ = std::move(source);
  retarget.target_ = std::move(target);
  retarget.link(mapped);
  retarget.ratio_ = leg_ratio(from, to);
  retarget.height_offset_ = retarget.ground_offset(reference);
  return retarget;
}

void Retarget::link(std::span<const int> mapped) {
  const Skeleton& to = *target_;
  links_.resize(to.joint_count());
  for (std::size_t j = 0; j < to.joint_count(); ++j) {
    Link& link = links_[j];
    link.source = mapped[j];
    if (link.source == no_parent) continue;
    int ancestor = to.parents()[j];
    while (ancestor != no_parent && mapped[static_cast<std::size_t>(ancestor)] == no_parent) {
      ancestor = to.parents()[static_cast<std::size_t>(ancestor)];
    }
    const Link* above = ancestor == no_parent ? nullptr : &links_[static_cast<std::size_t>(ancestor)];
    if (above == nullptr || keeps_rest_orientation(to.joint_names()[j])) {
      link.alignment = identity;
    } else if (const auto bone = bone_of(*source_, to, mapped, static_cast<int>(j))) {
      link.alignment = shortest_arc(bone->target, bone->source);
    } else {
      link.alignment = above->alignment;
    }
    link.ancestor_unalignment = above == nullptr ? identity : glm::conjugate(above->alignment);
    add_path(above == nullptr ? no_parent : above->source, link);
  }
}

void Retarget::add_path(int from, Link& link) {
  const Skeleton& source = *source_;
  const auto parent = [&source](int j) { return source.parents()[static_cast<std::size_t>(j)]; };
  int common = from;
  while (common != no_parent && common != link.source && !is_below(source, link.source, common)) common = parent(common);
  link.up_begin = path_.size();
  for (int j = from; j != common; j = parent(j)) path_.push_back(j);
  link.up_end = link.down_begin = path_.size();
  for (int j = link.source; j != common; j = parent(j)) path_.push_back(j);
  link.down_end = path_.size();
  std::reverse(path_.begin() + static_cast<std::ptrdiff_t>(link.down_begin), path_.end());
}

double Retarget::ground_offset(const Pose& reference) const {
  const Skeleton& from = *source_;
  const Skeleton& to = *target_;
  Pose target_pose(to);
  apply(reference, target_pose);
  WorldPose source_world(from);
  WorldPose target_world(to);
  forward_kinematics(from, reference, source_world);
  forward_kinematics(to, target_pose, target_world);
  auto source_feet = feet_of(from);
  auto target_feet = feet_of(to);
  if (!source_feet || !target_feet) source_feet = target_feet = std::nullopt;
  return ratio_ * lowest_foot_point(source_world, source_feet) - lowest_foot_point(target_world, target_feet);
}

std::size_t Retarget::mapped_joint_count() const {
  return static_cast<std::size_t>(std::count_if(links_.begin(), links_.end(), [](const Link& l) { return l.source != no_parent; }));
}

void Retarget::apply(const Pose& source_pose, Pose& target_pose) const {
  if (source_pose.local_rotations.size() != source_->joint_count() ||
      target_pose.local_rotations.size() != target_->joint_count()) {
    throw std::invalid_argument("Retarget::apply: a pose not sized for its skeleton (" +
                                std::to_string(source_->joint_count()) + " source joints, " +
                                std::to_string(target_->joint_count()) + " target joints)");
  }
  target_pose.root_translation = ratio_ * source_pose.root_translation + glm::dvec3(0.0, height_offset_, 0.0);
  const glm::dquat* source_rotations = source_pose.local_rotations.data();
  for (std::size_t j = 0; j < links_.size(); ++j) {
    const Link& link = links_[j];
    if (link.source == no_parent) {
      target_pose.local_rotations[j] = identity;
      continue;
    }
    // A_ancestor^-1 (W_ancestor^-1 W_joint in the source) A_joint.
    glm::dquat rotation = link.ancestor_unalignment;
    for (std::size_t k = link.up_begin; k < link.up_end; ++k) rotation = rotation * glm::conjugate(source_rotations[path_[k]]);
    for (std::size_t k = link.down_begin; k < link.down_end; ++k) rotation = rotation * source_rotations[path_[k]];
    target_pose.local_rotations[j] = rotation * link.alignment;
  }
}

Result<ClipPlayer, std::string> ClipPlayer::build(std::shared_ptr<const Clip> clip, const SharedSkeleton& target) {
  ClipPlayer player(std::move(clip));
  if (&player.clip_->skeleton() == target.get()) return player;
  auto retarget = Retarget::build(player.clip_->shared_skeleton(), target, player.clip_->frame(0));
  if (!retarget) return retarget.error();
  player.retarget_.emplace(std::move(retarget).value());
  player.source_pose_.emplace(player.clip_->skeleton());
  return player;
}

void ClipPlayer::sample(double time, bool loop, Pose& pose) {
  if (!retarget_) return clip_->sample(time, loop, pose);
  clip_->sample(time, loop, *source_pose_);
  retarget_->apply(*source_pose_, pose);
}

}  // namespace strider::motion
