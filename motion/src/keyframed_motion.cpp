#include "strider/motion/keyframed_motion.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string_view>

namespace strider::motion {
namespace {

const char* limb_name(Limb limb) {
  switch (limb) {
    case Limb::left_arm: return "left_arm";
    case Limb::right_arm: return "right_arm";
    case Limb::left_leg: return "left_leg";
    case Limb::right_leg: return "right_leg";
  }
  return "limb";
}

std::string number(double value) {
  char buffer[32];
  const auto written = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, written.ptr);
}

std::string in(std::string_view where, std::string_view error) {
  return std::string(where).append(": ").append(error);
}

Result<DistanceCurve, std::string> make_distance(const DistanceSpec& spec) {
  if (spec.kind == DistanceSpec::Kind::velocity) {
    if (spec.tension != 0.0) return std::string("velocity keys take no tension, got ").append(number(spec.tension));
    return DistanceCurve::from_velocity(spec.times, spec.values);
  }
  std::vector<CurvePoint<1>> distances;
  distances.reserve(spec.values.size());
  for (double value : spec.values) distances.emplace_back(value);
  auto curve = TimedCurve<1>::cardinal(spec.times, distances, spec.tension);
  if (!curve) return curve.error();
  return DistanceCurve::from_distance(std::move(curve).value());
}

Result<RotationTrack, std::string> make_track(const RotationTrackSpec& spec) {
  return RotationTrack::make(spec.times, spec.rotations, spec.interpolation);
}

Result<LimbOptions, std::string> limb_options(const SwivelSpec& swivel) {
  if (swivel.mode == SwivelMode::closest) {
    return std::string("swivel: closest needs the previous frame; use automatic, pole or angle");
  }
  if (!detail::is_finite(swivel.pole) || !std::isfinite(swivel.angle)) {
    return std::string("swivel: the pole and angle must be finite");
  }
  LimbOptions options;
  options.swivel.mode = swivel.mode;
  options.swivel.pole = swivel.pole;
  options.swivel.angle = swivel.angle;
  return options;
}

glm::dquat rotation_at(const std::variant<TimedCurve<3>, RotationTrack>& curve, double time) {
  if (const auto* euler = std::get_if<TimedCurve<3>>(&curve)) return rotation_from_euler(euler->at(time));
  return std::get<RotationTrack>(curve).at(time);
}

}  // namespace

Result<KeyframedMotion::Trajectory, std::string> KeyframedMotion::make_trajectory(const TrajectorySpec& spec) {
  auto path = Curve<3>::cardinal(spec.path.knots, spec.path.tension);
  if (!path) return in("path", path.error());
  auto distance = make_distance(spec.distance);
  const bool velocity = spec.distance.kind == DistanceSpec::Kind::velocity;
  if (!distance) return in(velocity ? "velocity" : "distance", distance.error());
  Trajectory trajectory{DoubleInterpolant(std::move(path).value(), std::move(distance).value()), std::nullopt};
  if (spec.orientation) {
    auto orientation = make_track(*spec.orientation);
    if (!orientation) return in("orientation", orientation.error());
    trajectory.orientation = std::move(orientation).value();
  }
  return trajectory;
}

Result<KeyframedMotion, std::string> KeyframedMotion::build(SharedSkeleton skeleton, KeyframedMotionSpec spec) {
  if (!skeleton) return std::string("no skeleton");
  if (!(std::isfinite(spec.duration) && spec.duration > 0.0)) {
    return std::string("duration: expected a finite number of seconds > 0, got ").append(number(spec.duration));
  }
  KeyframedMotion motion;
  motion.skeleton_ = skeleton;
  if (spec.pelvis) {
    auto pelvis = make_trajectory(*spec.pelvis);
    if (!pelvis) return in("pelvis", pelvis.error());
    motion.pelvis_ = std::move(pelvis).value();
  }

  // Which limb, if any, solves each joint: a channel there would be overwritten.
  std::vector<const char*> solved_by(skeleton->joint_count(), nullptr);
  for (const auto& [limb, effector] : spec.effectors) {
    const std::string where = std::string(limb_name(limb)).append(" effector");
    auto chain = LimbChain::build(skeleton, limb);
    if (!chain) return in(where, chain.error());
    auto trajectory = make_trajectory(effector.trajectory);
    if (!trajectory) return in(where, trajectory.error());
    auto options = limb_options(effector.swivel);
    if (!options) return in(where, options.error());
    for (int joint : {chain.value().root_joint(), chain.value().middle_joint(), chain.value().end_joint()}) {
      solved_by[joint] = limb_name(limb);
    }
    motion.effectors_.push_back({std::move(chain).value(), std::move(trajectory).value(), options.value()});
  }

  for (const auto& [name, keys] : spec.joints) {
    const std::string where = std::string("joint ").append(name);
    const auto joint = skeleton->find_joint(name);
    if (!joint) return in(where, std::string("no such joint in ").append(skeleton->name()));
    if (solved_by[*joint]) {
      return in(where, std::string("the ").append(solved_by[*joint]).append(" effector solves it"));
    }
    if (*joint == 0 && spec.pelvis && spec.pelvis->orientation) return in(where, "the pelvis orientation sets it");
    if (const auto* euler = std::get_if<EulerTrackSpec>(&keys)) {
      auto curve = TimedCurve<3>::cardinal(euler->times, euler->angles, euler->tension);
      if (!curve) return in(where, curve.error());
      motion.channels_.push_back({*joint, std::move(curve).value()});
    } else {
      auto track = make_track(std::get<RotationTrackSpec>(keys));
      if (!track) return in(where, track.error());
      motion.channels_.push_back({*joint, std::move(track).value()});
    }
  }
  motion.spec_ = std::move(spec);
  return motion;
}

void KeyframedMotion::sample(double time, Pose& pose) const {
  const Skeleton& skeleton = *skeleton_;
  if (pose.local_rotations.size() != skeleton.joint_count()) {
    throw std::invalid_argument("KeyframedMotion::sample: the pose is not sized for the skeleton");
  }
  time = time > 0.0 ? std::min(time, spec_.duration) : 0.0;
  std::fill(pose.local_rotations.begin(), pose.local_rotations.end(), glm::dquat(1.0, 0.0, 0.0, 0.0));
  pose.root_translation = glm::dvec3(0.0);
  if (pelvis_) {
    pose.root_translation = pelvis_->centre.position(time) - skeleton.rest_centres()[0];
    if (pelvis_->orientation) pose.local_rotations[0] = pelvis_->orientation->at(time);
  }
  for (const Channel& channel : channels_) pose.local_rotations[channel.joint] = rotation_at(channel.curve, time);
  for (const Effector& effector : effectors_) {
    LimbGoal goal;
    goal.position = effector.trajectory.centre.position(time);
    if (effector.trajectory.orientation) {
      goal.kind = GoalKind::pose;
      goal.orientation = effector.trajectory.orientation->at(time);
    }
    effector.chain.solve(goal, effector.options, pose);
  }
}

}  // namespace strider::motion
