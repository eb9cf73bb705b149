#pragma once
// The protocol's operations. Each reads its request's fields, calls the motion library and returns
// its result object (or writes it, for the replies whose cost matters); a fault is thrown (fault.h)
// and becomes the error reply.

#include <initializer_list>
#include <string_view>

#include "fields.h"
#include "json_text.h"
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
Json gait_sample(const Field& request, Context& context);
Json gait_report(const Field& request, Context& context);
Json motion_sample(const Field& request, Context& context);
Json export_bvh(const Field& request, Context& context);
Json export_gltf(const Field& request, Context& context);
Json gait_stream(const Field& request, Context& context);
Json stream_update(const Field& request, Context& context);
Json stream_stop(const Field& request, Context& context);

}  // namespace strider::protocol
