// pose.fk and ik.solve: forward kinematics of a pose, and the SRS limb solver.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>

#include "fault.h"
#include "motion_fields.h"
#include "operations.h"
#include "strider/motion/joint_limits.h"
#include "strider/motion/limb_ik.h"

namespace strider::protocol {
namespace {

using motion::GoalKind;
using motion::LimbChain;
using motion::LimbGoal;
using motion::Pose;
using motion::SharedSkeleton;
using motion::Skeleton;
using motion::SwivelMode;

constexpr std::array<std::pair<const char*, GoalKind>, 3> goal_kinds = {{
    {"position", GoalKind::position}, {"pose", GoalKind::pose}, {"aim", GoalKind::aim}}};
constexpr std::array<std::pair<const char*, motion::GoalFrame>, 2> goal_frames = {{
    {"world", motion::GoalFrame::world}, {"chain_parent", motion::GoalFrame::chain_parent}}};
constexpr std::array<std::pair<const char*, SwivelMode>, 4> swivel_modes = {{
    {"automatic", SwivelMode::automatic}, {"angle", SwivelMode::angle}, {"pole", SwivelMode::pole},
    {"closest", SwivelMode::closest}}};

// Picks the value named by a string field among `choices`, rejecting any other.
template <class T, std::size_t N>
T choice_of(const Field& field, const std::array<std::pair<const char*, T>, N>& choices) {
  const std::string& name = field.string();
  for (const auto& [choice, value] : choices) {
    if (name == choice) return value;
  }
  std::string names;
  for (const auto& choice : choices) names.append(names.empty() ? "" : ", ").append(quote(choice.first));
  field.reject(joined("expected one of ", names, "; got ", quote(name)));
}

void read_euler(const Field& euler, const Skeleton& skeleton, const std::vector<bool>& rotated, Pose& pose) {
  for (const auto& [name, angles] : euler.members()) {
    const int joint = joint_of(skeleton, name, angles);
    if (rotated[joint]) angles.reject("the joint is in \"rotations\" too");
    pose.local_rotations[joint] = motion::rotation_from_euler(vector_of(angles));
  }
}

// Sets the pose's root translation and local rotations from the fields "root" and "rotations", where
// present; returns which joints it rotated.
std::vector<bool> read_pose(const Object& fields, const Skeleton& skeleton, Pose& pose) {
  if (const auto root = fields.optional("root")) pose.root_translation = vector_of(*root);
  const auto rotations = fields.optional("rotations");
  return rotations ? read_rotations(*rotations, skeleton, pose) : std::vector<bool>(skeleton.joint_count(), false);
}

// The limb `limb` of the humanoid named `humanoid`, whose skeleton is `skeleton`, as the registry
// holds it (unless the name was loaded anew since the skeleton was found); not_found at `path` when
// the humanoid has no such limb.
std::shared_ptr<const LimbChain> limb_chain_of(motion::Limb limb, std::string_view humanoid, const SharedSkeleton& skeleton,
                                               const HumanoidRegistry& humanoids, std::string_view path) {
  if (auto held = humanoids.find_limb(humanoid, limb); held && &held->skeleton() == skeleton.get()) return held;
  auto chain = LimbChain::build(skeleton, limb);
  if (!chain) {
    const auto name = std::find_if(limb_names.begin(), limb_names.end(), [&](const auto& entry) { return entry.second == limb; });
    throw Fault{ErrorCode::not_found, joined("the humanoid has no ", name->first, ": ", chain.error()), std::string(path)};
  }
  return std::make_shared<const LimbChain>(std::move(chain).value());
}

// The chain `field` names on the humanoid `humanoid` names, whose skeleton is `skeleton`: an arm or
// leg as the registry holds it, or three joints.
std::shared_ptr<const LimbChain> chain_of(const Field& field, const Field& humanoid, const SharedSkeleton& skeleton,
                                          const HumanoidRegistry& humanoids) {
  if (field.value().is_string()) {
    return limb_chain_of(choice_of(field, limb_names), humanoid.string(), skeleton, humanoids, field.path());
  }
  constexpr std::array<const char*, 3> parts = {"root", "middle", "end"};
  const Object joints = field.object({parts[0], parts[1], parts[2]});
  std::array<std::string, 3> names;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const Field name = joints.required(parts[i]);
    names[i] = name.string();
    joint_of(*skeleton, names[i], name);
  }
  auto chain = LimbChain::build(skeleton, names[0], names[1], names[2]);
  if (!chain) field.reject(chain.error());
  return std::make_shared<const LimbChain>(std::move(chain).value());
}

LimbGoal goal_of(const Field& field) {
  const Object fields = field.object({"kind", "frame", "position", "orientation", "axis", "target"});
  LimbGoal goal;
  goal.kind = choice_of(fields.required("kind"), goal_kinds);
  if (const auto frame = fields.optional("frame")) goal.frame = choice_of(*frame, goal_frames);
  goal.position = vector_of(fields.required("position"));
  if (goal.kind == GoalKind::pose) {
    goal.orientation = rotation_of(fields.required("orientation"));
  } else {
    fields.forbid({"orientation"}, "is only for pose goals");
  }
  if (goal.kind == GoalKind::aim) {
    const Field axis = fields.required("axis");
    goal.aim_axis = vector_of(axis);
    if (!(glm::length(goal.aim_axis) > 1e-12)) axis.reject("expected a non-zero direction");
    const Field target = fields.required("target");
    goal.aim_target = vector_of(target);
    if (!(glm::length(goal.aim_target - goal.position) > 1e-12)) target.reject("expected a point away from the goal's position");
  } else {
    fields.forbid({"axis", "target"}, "is only for aim goals");
  }
  return goal;
}

// The swivel asked for; a closest swivel without an angle starts from the input pose's, which
// `from_pose` says for ik_solve to fill in.
motion::SwivelChoice swivel_of(const Field& field, bool& from_pose) {
  const Object fields = field.object({"mode", "angle", "pole"});
  motion::SwivelChoice swivel;
  swivel.mode = choice_of(fields.required("mode"), swivel_modes);
  switch (swivel.mode) {
    case SwivelMode::automatic: fields.forbid({"angle", "pole"}, "is not for the automatic swivel"); break;
    case SwivelMode::angle:
      swivel.angle = fields.required("angle").number();
      fields.forbid({"pole"}, "is only for the pole swivel");
      break;
    case SwivelMode::closest:
      from_pose = !fields.optional("angle");
      swivel.angle = fields.number_or("angle", 0.0);
      fields.forbid({"pole"}, "is only for the pole swivel");
      break;
    case SwivelMode::pole:
      swivel.pole = vector_of(fields.required("pole"));
      fields.forbid({"angle"}, "is not for the pole swivel");
      break;
  }
  return swivel;
}

motion::LimbOptions limb_options_of(const Object& request, bool& swivel_from_pose) {
  motion::LimbOptions options;
  if (const auto swivel = request.optional("swivel")) options.swivel = swivel_of(*swivel, swivel_from_pose);
  const auto field = request.optional("options");
  if (field) {
    const Object fields = field->object({"limits", "soften", "weight"});
    options.enforce_limits = fields.boolean_or("limits", true);
    options.soften = fields.number_or("soften", 0.0);
    if (!(options.soften >= 0.0)) fields.required("soften").reject("expected a distance of 0 or more");
    options.weight = fields.number_or("weight", 1.0);
    if (!(options.weight >= 0.0 && options.weight <= 1.0)) fields.required("weight").reject("expected a weight in [0, 1]");
  }
  options.report_feasible_arcs = options.enforce_limits;
  return options;
}

// The lean reader's side of ik.solve: the fields read from a JsonDocument as ik_solve's fields read
// them from the value tree, each function empty (or false) where ik_solve's would fault or where
// the shape is not one the lean reader takes; the general reader then answers.
namespace lean {

using Kind = JsonDocument::Kind;

// The members of the object at `object`, found among `names` (at[i] the index of names[i]); false
// for a value that is no object or a member of another name.
template <std::size_t N>
bool members_of(const JsonDocument& document, std::uint32_t object, const std::array<std::string_view, N>& names,
                std::array<std::optional<std::uint32_t>, N>& at) {
  if (document.at(object).kind != Kind::object) return false;
  for (std::uint32_t i = JsonDocument::first_within(object); i < document.at(object).end; i = document.at(i).end) {
    const auto name = std::find(names.begin(), names.end(), document.at(i).name);
    if (name == names.end()) return false;
    at[static_cast<std::size_t>(name - names.begin())] = i;
  }
  return true;
}

std::optional<std::string_view> string_of(const JsonDocument& document, std::uint32_t index) {
  if (document.at(index).kind != Kind::string) return std::nullopt;
  return document.at(index).text;
}

std::optional<double> number_of(const JsonDocument& document, std::uint32_t index) {
  if (document.at(index).kind != Kind::number) return std::nullopt;
  return document.at(index).number;
}

template <class T, std::size_t N>
std::optional<T> choice_of(const JsonDocument& document, std::uint32_t index, const std::array<std::pair<const char*, T>, N>& choices) {
  const auto name = string_of(document, index);
  if (!name) return std::nullopt;
  for (const auto& [choice, value] : choices) {
    if (*name == choice) return value;
  }
  return std::nullopt;
}

template <std::size_t N>
bool numbers_of(const JsonDocument& document, std::uint32_t array, std::array<double, N>& out) {
  const JsonDocument::Value& value = document.at(array);
  if (value.kind != Kind::array || value.size != N) return false;
  std::size_t k = 0;
  for (std::uint32_t i = JsonDocument::first_within(array); i < value.end; i = document.at(i).end) {
    const auto number = number_of(document, i);
    if (!number) return false;
    out[k++] = *number;
  }
  return true;
}

// As vector_of and rotation_of (motion_fields.h).
std::optional<glm::dvec3> vector_of(const JsonDocument& document, std::uint32_t index) {
  std::array<double, 3> v{};
  if (!numbers_of(document, index, v)) return std::nullopt;
  for (double coordinate : v) {
    if (!(std::abs(coordinate) <= max_coordinate)) return std::nullopt;
  }
  return glm::dvec3(v[0], v[1], v[2]);
}

std::optional<glm::dquat> rotation_of(const JsonDocument& document, std::uint32_t index) {
  std::array<double, 4> q{};
  if (!numbers_of(document, index, q)) return std::nullopt;
  const glm::dquat rotation(q[0], q[1], q[2], q[3]);
  const double length = glm::length(rotation);
  if (!(std::abs(length - 1.0) <= 1e-6)) return std::nullopt;
  return rotation / length;
}

// As goal_of.
std::optional<LimbGoal> goal_of(const JsonDocument& document, std::uint32_t index) {
  constexpr std::array<std::string_view, 6> names = {"kind", "frame", "position", "orientation", "axis", "target"};
  std::array<std::optional<std::uint32_t>, names.size()> at{};
  if (!members_of(document, index, names, at) || !at[0] || !at[2]) return std::nullopt;
  LimbGoal goal;
  const auto kind = choice_of(document, *at[0], goal_kinds);
  const auto position = vector_of(document, *at[2]);
  if (!kind || !position) return std::nullopt;
  goal.kind = *kind;
  goal.position = *position;
  if (at[1]) {
    const auto frame = choice_of(document, *at[1], goal_frames);
    if (!frame) return std::nullopt;
    goal.frame = *frame;
  }
  if ((goal.kind == GoalKind::pose) != at[3].has_value()) return std::nullopt;
  if (goal.kind == GoalKind::pose) {
    const auto orientation = rotation_of(document, *at[3]);
    if (!orientation) return std::nullopt;
    goal.orientation = *orientation;
  }
  if ((goal.kind == GoalKind::aim) != (at[4] || at[5]) || (goal.kind == GoalKind::aim && !(at[4] && at[5]))) return std::nullopt;
  if (goal.kind == GoalKind::aim) {
    const auto axis = vector_of(document, *at[4]);
    const auto target = vector_of(document, *at[5]);
    if (!axis || !(glm::length(*axis) > 1e-12) || !target || !(glm::length(*target - goal.position) > 1e-12)) return std::nullopt;
    goal.aim_axis = *axis;
    goal.aim_target = *target;
  }
  return goal;
}

// As swivel_of.
bool swivel_of(const JsonDocument& document, std::uint32_t index, motion::SwivelChoice& swivel, bool& from_pose) {
  constexpr std::array<std::string_view, 3> names = {"mode", "angle", "pole"};
  std::array<std::optional<std::uint32_t>, names.size()> at{};
  if (!members_of(document, index, names, at) || !at[0]) return false;
  const auto mode = choice_of(document, *at[0], swivel_modes);
  if (!mode) return false;
  swivel.mode = *mode;
  const bool wants_angle = swivel.mode == SwivelMode::angle;
  const bool takes_angle = wants_angle || swivel.mode == SwivelMode::closest;
  const bool wants_pole = swivel.mode == SwivelMode::pole;
  if ((at[1] && !takes_angle) || (wants_angle && !at[1]) || at[2].has_value() != wants_pole) return false;
  if (at[1]) {
    const auto angle = number_of(document, *at[1]);
    if (!angle) return false;
    swivel.angle = *angle;
  }
  from_pose = swivel.mode == SwivelMode::closest && !at[1];
  if (wants_pole) {
    const auto pole = vector_of(document, *at[2]);
    if (!pole) return false;
    swivel.pole = *pole;
  }
  return true;
}

// As limb_options_of's "options".
bool options_of(const JsonDocument& document, std::uint32_t index, motion::LimbOptions& options) {
  constexpr std::array<std::string_view, 3> names = {"limits", "soften", "weight"};
  std::array<std::optional<std::uint32_t>, names.size()> at{};
  if (!members_of(document, index, names, at)) return false;
  if (at[0]) {
    if (document.at(*at[0]).kind != Kind::boolean) return false;
    options.enforce_limits = document.at(*at[0]).truth;
  }
  if (at[1]) {
    const auto soften = number_of(document, *at[1]);
    if (!soften || !(*soften >= 0.0)) return false;
    options.soften = *soften;
  }
  if (at[2]) {
    const auto weight = number_of(document, *at[2]);
    if (!weight || !(*weight >= 0.0 && *weight <= 1.0)) return false;
    options.weight = *weight;
  }
  return true;
}

}  // namespace lean

void write_solution(JsonText& out, const LimbChain& chain, const motion::LimbRotations& rotations,
                    const motion::LimbSolution& solution) {
  const auto names = chain.skeleton().joint_names();
  out.begin_object();
  out.key("rotations");
  out.begin_object();
  out.key(names[chain.root_joint()]);
  out.rotation(rotations.root);
  out.key(names[chain.middle_joint()]);
  out.rotation(rotations.middle);
  out.key(names[chain.end_joint()]);
  out.rotation(rotations.end);
  out.end_object();
  out.key("reached");
  out.boolean(solution.reached);
  out.key("limits_met");
  out.boolean(solution.limits_met);
  out.key("residual");
  out.number(solution.residual);
  out.key("orientation_residual");
  out.number(solution.orientation_residual);
  out.key("swivel");
  out.number(solution.swivel);
  out.key("hinge_angle");
  out.number(solution.hinge_angle);
  if (const auto arcs = solution.feasible_arcs()) {
    out.key("feasible_arcs");
    out.begin_array();
    for (const motion::SwivelArc& arc : std::span(arcs->arcs).first(arcs->count)) {
      out.begin_array();
      out.number(arc.start);
      out.number(arc.end);
      out.end_array();
    }
    out.end_array();
  }
  out.end_object();
}

// Solves `goals` from `pose` and writes ik.solve's result: one solution, or a batch's array.
void solve_and_write(const LimbChain& chain, std::span<const LimbGoal> goals, const motion::LimbOptions& options,
                     const Pose& pose, bool batch, std::span<motion::LimbRotations> rotations,
                     std::span<motion::LimbSolution> solutions, JsonText& result) {
  chain.solve_batch(goals, options, pose, rotations, solutions);
  // Every goal the fields let through is one the solver takes.
  for (const motion::LimbSolution& solution : solutions) {
    if (solution.status == motion::LimbStatus::invalid_goal) fail(ErrorCode::internal, "the solver refused a goal");
  }
  result.begin_object();
  result.key(batch ? "solutions" : "solution");
  if (batch) result.begin_array();
  for (std::size_t i = 0; i < goals.size(); ++i) write_solution(result, chain, rotations[i], solutions[i]);
  if (batch) result.end_array();
  result.end_object();
}

}  // namespace

void pose_fk(const Field& request, Context& context, JsonText& result) {
  const Object fields = operation_fields(request, {"humanoid", "root", "rotations", "euler"});
  const SharedSkeleton skeleton = humanoid_of(fields, context.humanoids);
  Pose pose(*skeleton);
  const std::vector<bool> rotated = read_pose(fields, *skeleton, pose);
  if (const auto euler = fields.optional("euler")) read_euler(*euler, *skeleton, rotated, pose);
  motion::WorldPose world(*skeleton);
  motion::forward_kinematics(*skeleton, pose, world);
  const auto names = skeleton->joint_names();
  const auto by_joint = [&](std::string_view key, auto write_value) {
    result.key(key);
    result.begin_object();
    for (std::size_t i = 0; i < names.size(); ++i) {
      result.key(names[i]);
      write_value(i);
    }
    result.end_object();
  };
  result.begin_object();
  by_joint("positions", [&](std::size_t i) { result.vector(world.positions[i]); });
  by_joint("orientations", [&](std::size_t i) { result.rotation(world.orientations[i]); });
  result.end_object();
}

void ik_solve(const Field& request, Context& context, JsonText& result) {
  const Object fields = operation_fields(request, {"humanoid", "chain", "goal", "goals", "swivel", "options", "pose"});
  const SharedSkeleton skeleton = humanoid_of(fields, context.humanoids);
  const std::shared_ptr<const LimbChain> held_chain =
      chain_of(fields.required("chain"), fields.required("humanoid"), skeleton, context.humanoids);
  const LimbChain& chain = *held_chain;
  const auto batch = fields.optional("goals");
  std::vector<Field> goal_fields;
  if (batch) {
    fields.forbid({"goal"}, "cannot come with \"goals\": give one of them");
    goal_fields = batch->elements();
    if (goal_fields.empty()) batch->reject("expected 1 to max_batch goals; got none");
    if (goal_fields.size() > context.options.limits.max_batch) {
      fail(ErrorCode::limit_exceeded, joined("a batch of ", std::to_string(goal_fields.size()), " goals, more than max_batch (",
                                             std::to_string(context.options.limits.max_batch), ")"));
    }
  } else {
    goal_fields.push_back(fields.required("goal"));
  }
  std::vector<LimbGoal> goals;
  goals.reserve(goal_fields.size());
  for (const Field& goal : goal_fields) goals.push_back(goal_of(goal));
  bool swivel_from_pose = false;
  motion::LimbOptions options = limb_options_of(fields, swivel_from_pose);
  Pose pose(*skeleton);  // the input pose
  if (const auto input = fields.optional("pose")) read_pose(input->object({"root", "rotations"}), *skeleton, pose);
  if (swivel_from_pose) options.swivel.angle = chain.swivel(pose);

  std::vector<motion::LimbRotations> rotations(goals.size());
  std::vector<motion::LimbSolution> solutions(goals.size());
  solve_and_write(chain, goals, options, pose, batch.has_value(), rotations, solutions, result);
}

std::optional<LeanIkSolve> read_lean_ik_solve(const JsonDocument& document) {
  constexpr std::array<std::string_view, 7> names = {"id", "op", "humanoid", "chain", "goal", "swivel", "options"};
  std::array<std::optional<std::uint32_t>, names.size()> at{};
  if (!lean::members_of(document, 0, names, at) || !at[2] || !at[3] || !at[4]) return std::nullopt;
  LeanIkSolve request;
  const auto humanoid = lean::string_of(document, *at[2]);
  const auto limb = lean::choice_of(document, *at[3], limb_names);
  const auto goal = lean::goal_of(document, *at[4]);
  if (!humanoid || !limb || !goal) return std::nullopt;
  request.humanoid = *humanoid;
  request.limb = *limb;
  request.goal = *goal;
  if (at[5] && !lean::swivel_of(document, *at[5], request.options.swivel, request.swivel_from_pose)) return std::nullopt;
  if (at[6] && !lean::options_of(document, *at[6], request.options)) return std::nullopt;
  request.options.report_feasible_arcs = request.options.enforce_limits;
  return request;
}

void ik_solve(const LeanIkSolve& request, Context& context, JsonText& result) {
  const SharedSkeleton skeleton = context.humanoids.find(request.humanoid);
  if (!skeleton) missing_humanoid(request.humanoid, "$.humanoid");
  const std::shared_ptr<const LimbChain> chain = limb_chain_of(request.limb, request.humanoid, skeleton, context.humanoids, "$.chain");
  motion::LimbOptions options = request.options;
  const Pose pose(*skeleton);
  if (request.swivel_from_pose) options.swivel.angle = chain->swivel(pose);
  std::array<motion::LimbRotations, 1> rotations{};
  std::array<motion::LimbSolution, 1> solutions{};
  solve_and_write(*chain, std::span(&request.goal, 1), options, pose, false, rotations, solutions, result);
}

}  // namespace strider::protocol
