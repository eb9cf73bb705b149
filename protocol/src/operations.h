#pragma once
// The protocol's operations. Each reads its request's fields, calls the motion library and returns
// its result object (or writes it, for the replies whose cost matters); a fault is thrown (fault.h)
// and becomes the error reply.

#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>

#include "fields.h"
#include "json_document.h"
#include "json_text.h"
#include "strider/motion/limb_ik.h"
#include "strider/protocol/humanoid_registry.h"
#include "strider/protocol/options.h"
#include "strider/protocol/stream.h"

namespace strider::protocol {

// What operations share: the configuration, and the humanoids (the only state that changes).
struct Context {
  const ServiceOptions& options;
  HumanoidRegistry& humanoids;
  StreamHost* streams;  // the connection's, or none where there is no connection
};

using Operation = Json (*)(const Field& request, Context& context);
// An operation that writes its result object as text instead: for the replies whose cost matters.
using WrittenOperation = void (*)(const Field& request, Context& context, JsonText& result);

// The request's object, whose members may be the envelope's ("id", "op") and `names`.
Object operation_fields(const Field& request, std::initializer_list<std::string_view> names);

Json server_info(const Field& request, Context& context);
Json humanoid_list(const Field& request, Context& context);
Json humanoid_describe(const Field& request, Context& context);
Json humanoid_load(const Field& request, Context& context);
Json humanoid_unload(const Field& request, Context& context);
void pose_fk(const Field& request, Context& context, JsonText& result);
void ik_solve(const Field& request, Context& context, JsonText& result);

// An ik.solve of the usual shape — a limb by name, one goal, a swivel and options — read by the lean
// reader (json_document.h) into plain values, with no value tree. Any other shape, and any field the
// general reader would refuse, reads as nothing: the general reader answers it, or says what is wrong.
// For what both read, both answers are the same.
struct LeanIkSolve {
  std::string humanoid;
  motion::Limb limb = motion::Limb::left_arm;
  motion::LimbGoal goal;
  motion::LimbOptions options;
  bool swivel_from_pose = false;  // a closest swivel without an angle: the rest pose's
};
std::optional<LeanIkSolve> read_lean_ik_solve(const JsonDocument& document);
void ik_solve(const LeanIkSolve& request, Context& context, JsonText& result);
Json gait_sample(const Field& request, Context& context);
Json gait_report(const Field& request, Context& context);
Json motion_sample(const Field& request, Context& context);
Json export_bvh(const Field& request, Context& context);
Json export_gltf(const Field& request, Context& context);
Json gait_stream(const Field& request, Context& context);
Json stream_update(const Field& request, Context& context);
Json stream_stop(const Field& request, Context& context);

}  // namespace strider::protocol
