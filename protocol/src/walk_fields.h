#pragma once
// Reading a walk from a request: its gait, how it begins and ends, its ground path and its gait
// changes; shared by gait.sample, export.bvh, export.gltf and the streams.

#include <array>
#include <optional>
#include <string_view>
#include <vector>

#include "fields.h"
#include "strider/motion/curve.h"
#include "strider/motion/gait_parameters.h"
#include "strider/motion/walk.h"
#include "strider/protocol/options.h"

namespace strider::protocol {

// Everything a walk is built from but the humanoid: building it again gives the same walk.
struct WalkSpec {
  motion::ResolvedGait gait;
  std::optional<motion::Curve<2>> path;
  motion::WalkEnds ends;
  std::vector<motion::GaitChange> changes;
};

// A time of a walk, which may be before 0 (a walk from standing stands until then); limit_exceeded
// further from 0 than max_seconds.
double time_of(const Field& field, const Limits& limits);

// The field "fps": above 0, limit_exceeded above max_fps.
// The least frame rate a request may ask for: a frame every 100 s. Slower, frame times leave the
// range a stream's clock keeps.
inline constexpr double min_fps = 0.01;

double fps_of(const Object& fields, const Limits& limits);

// A "gait" object's parameters resolved for a humanoid of `body_height`; bad_request naming `field`.
motion::ResolvedGait gait_of(const Field& field, double body_height);

// The fields "gait", "from_standing", "stop_after", "path" and "changes" of `fields`.
WalkSpec walk_spec_of(const Object& fields, const motion::Skeleton& skeleton, const Limits& limits);

// The walk of `spec`; a walk the library refuses is blamed on the field at `path` (the walk's object).
motion::Walk walk_of(const motion::SharedSkeleton& skeleton, const WalkSpec& spec, const std::string& path);
// `walk` with `change` after its own changes, as walk_of builds it with the change appended to its
// spec's; a change the library refuses is blamed on the field at `path`.
motion::Walk walk_with_change(const motion::Walk& walk, const motion::GaitChange& change, const std::string& path);

Json gait_json(const motion::ResolvedGait& gait);

// A walking frame's contact points, in the order frames carry them: left heel, left ball, right
// heel, right ball (PROTOCOL.md, "Contacts").
inline constexpr std::array<std::string_view, 4> contact_point_names = {"l_heel", "l_ball", "r_heel", "r_ball"};

// The world positions of the contact points of `feet` (left, right) in a pose whose forward
// kinematics `world` holds, in contact_point_names' order, and whether each is on the ground.
struct FrameContacts {
  std::array<glm::dvec3, 4> points{};
  std::array<bool, 4> down{};
};
FrameContacts frame_contacts(const std::array<motion::FootPoints, 2>& feet, const motion::WorldPose& world,
                             const motion::FootContacts& contacts);

// {"l_heel": [x, y, z], ..., "down": ["l_ball", ...]}
Json contacts_json(const FrameContacts& contacts);

}  // namespace strider::protocol
