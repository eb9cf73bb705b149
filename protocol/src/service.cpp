#include "strider/protocol/service.h"

#include <exception>
#include <utility>
#include <vector>

#include "fault.h"
#include "operations.h"
#include "request_text.h"

namespace strider::protocol {
namespace {

constexpr std::pair<std::string_view, Operation> operations[] = {
    {"server.info", server_info},     {"humanoid.list", humanoid_list},   {"humanoid.describe", humanoid_describe},
    {"humanoid.load", humanoid_load}, {"humanoid.unload", humanoid_unload}, {"pose.fk", pose_fk},
    {"ik.solve", ik_solve},           {"gait.sample", gait_sample},       {"motion.sample", motion_sample},
    {"export.bvh", export_bvh},       {"gait.stream", gait_stream},       {"stream.update", stream_update},
    {"stream.stop", stream_stop},     {"gait.report", gait_report},       {"export.gltf", export_gltf},
};

// For when not even an error reply can be made, memory being out.
constexpr std::string_view unrepliable =
    R"({"id":null,"ok":false,"error":{"code":"internal","message":"the reply could not be made"}})";

Json read_request(std::string_view text, const Limits& limits, Json& id) {
  if (text.size() > limits.max_message_bytes) {
    fail(ErrorCode::limit_exceeded, joined("the request has ", std::to_string(text.size()), " bytes, more than max_message_bytes (",
                                           std::to_string(limits.max_message_bytes), ")"));
  }
  return parse_request(text, id);
}

// The id to echo: a string, a number or null (also for none).
Json id_of(const Json& request) {
  const auto id = request.find("id");
  if (id == request.end() || id->is_null()) return nullptr;
  if (!id->is_string() && !id->is_number()) {
    Field(*id, "$.id").reject(joined("expected a string, a number or null, got ", described(*id)));
  }
  return *id;
}

const std::pair<std::string_view, Operation>& operation_of(const Json& request) {
  const auto op = request.find("op");
  if (op == request.end()) throw Fault{ErrorCode::bad_request, "missing field \"op\"", "$.op"};
  const std::string& name = Field(*op, "$.op").string();
  for (const auto& operation : operations) {
    if (operation.first == name) return operation;
  }
  fail(ErrorCode::unknown_op, joined("no operation named ", Json(name).dump()));
}

Json success(Json id, Json result) { return {{"id", std::move(id)}, {"ok", true}, {"result", std::move(result)}}; }

Json failure(Json id, const Fault& fault) {
  Json error = {{"code", code_name(fault.code)}, {"message", fault.message}};
  if (fault.field) error["field"] = *fault.field;
  return {{"id", std::move(id)}, {"ok", false}, {"error", std::move(error)}};
}

std::string text_of(const Json& reply) {
  // A message may quote a model file, whose bytes need not be UTF-8.
  return reply.dump(-1, ' ', false, Json::error_handler_t::replace);
}

Answer answer_of(std::string_view request_json, Context& context) {
  Answer answer;
  Json id;
  try {
    const Json request = read_request(request_json, context.options.limits, id);
    id = id_of(request);
    const auto& [name, operation] = operation_of(request);
    answer.op = name;
    answer.reply = text_of(success(id, operation(Field(request, "$"), context)));
    answer.outcome = "ok";
  } catch (const Fault& fault) {
    answer.reply = text_of(failure(id, fault));
    answer.outcome = code_name(fault.code);
  } catch (const std::exception& error) {
    answer.reply = text_of(failure(id, {ErrorCode::internal, joined("internal error: ", error.what()), std::nullopt}));
    answer.outcome = code_name(ErrorCode::internal);
  }
  return answer;
}

}  // namespace

Object operation_fields(const Field& request, std::initializer_list<std::string_view> names) {
  std::vector<std::string_view> all = {"id", "op"};
  all.insert(all.end(), names);
  return request.object(std::span<const std::string_view>(all));
}

Service::Service(ServiceOptions options)
    : options_(std::move(options)), humanoids_(options_.limits.max_humanoids) {}

Answer Service::answer(std::string_view request_json, StreamHost* streams) {
  try {
    Context context{options_, humanoids_, streams};
    return answer_of(request_json, context);
  } catch (...) {
    return {std::string(unrepliable), "", std::string(code_name(ErrorCode::internal))};
  }
}

std::string Service::overloaded(std::string_view request_json) const {
  try {
    Json id;
    try {
      id = id_of(read_request(request_json, options_.limits, id));
    } catch (const Fault&) {
      // Whatever of the id could be read is echoed.
    }
    return text_of(failure(id, {ErrorCode::overloaded, "the server is too busy; try again later", std::nullopt}));
  } catch (...) {
    return std::string(unrepliable);
  }
}

}  // namespace strider::protocol
