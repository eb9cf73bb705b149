#include "strider/protocol/service.h"

#include <exception>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "fault.h"
#include "operations.h"
#include "request_text.h"

namespace strider::protocol {
namespace {

// How long an operation may work: briefly, or at length (building walks, sampling many frames).
enum class Work { brief, long_work };

struct OperationEntry {
  std::string_view name;
  Operation operation;        // one of the two
  WrittenOperation written;
  Work work;
};

constexpr OperationEntry operations[] = {
    {"server.info", server_info, nullptr, Work::brief},
    {"humanoid.list", humanoid_list, nullptr, Work::brief},
    {"humanoid.describe", humanoid_describe, nullptr, Work::brief},
    {"humanoid.load", humanoid_load, nullptr, Work::long_work},
    {"humanoid.unload", humanoid_unload, nullptr, Work::brief},
    {"pose.fk", nullptr, pose_fk, Work::brief},
    {"ik.solve", nullptr, ik_solve, Work::brief},
    {"gait.sample", gait_sample, nullptr, Work::long_work},
    {"motion.sample", motion_sample, nullptr, Work::long_work},
    {"export.bvh", export_bvh, nullptr, Work::long_work},
    {"gait.stream", gait_stream, nullptr, Work::long_work},
    {"stream.update", stream_update, nullptr, Work::long_work},
    {"stream.stop", stream_stop, nullptr, Work::brief},
    {"gait.report", gait_report, nullptr, Work::long_work},
    {"export.gltf", export_gltf, nullptr, Work::long_work},
};

// For when not even an error reply can be made, memory being out.
constexpr std::string_view unrepliable =
    R"({"id":null,"ok":false,"error":{"code":"internal","message":"the reply could not be made"}})";

Json parse_within_limits(std::string_view text, const Limits& limits) {
  if (text.size() > limits.max_message_bytes) {
    fail(ErrorCode::limit_exceeded, joined("the request has ", std::to_string(text.size()), " bytes, more than max_message_bytes (",
                                           std::to_string(limits.max_message_bytes), ")"));
  }
  return parse_request(text, limits);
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

const OperationEntry& operation_of(const Json& request) {
  const auto op = request.find("op");
  if (op == request.end()) throw Fault{ErrorCode::bad_request, "missing field \"op\"", "$.op"};
  const std::string& name = Field(*op, "$.op").string();
  for (const auto& operation : operations) {
    if (operation.name == name) return operation;
  }
  fail(ErrorCode::unknown_op, joined("no operation named ", quote(name)));
}

Json failure(Json id, const Fault& fault) {
  Json error = {{"code", code_name(fault.code)}, {"message", fault.message}};
  if (fault.field) error["field"] = *fault.field;
  return {{"id", std::move(id)}, {"ok", false}, {"error", std::move(error)}};
}

std::string text_of(const Json& reply) {
  // A message may quote a model file, whose bytes need not be UTF-8.
  return reply.dump(-1, ' ', false, Json::error_handler_t::replace);
}

// {"id":...,"ok":true,"result":...}, the result returned or written by `operation`.
std::string success(const Json& id, const OperationEntry& operation, const Field& request, Context& context) {
  constexpr std::size_t usual_reply_bytes = 512;  // an ik.solve's, in one allocation
  std::string reply;
  reply.reserve(usual_reply_bytes);
  reply.append(R"({"id":)");
  reply.append(text_of(id)).append(R"(,"ok":true,"result":)");
  if (operation.written) {
    JsonText result(reply);
    operation.written(request, context, result);
  } else {
    reply.append(text_of(operation.operation(request, context)));
  }
  reply.push_back('}');
  return reply;
}

}  // namespace

// The request's value and operation, or the fault that reading it met. The id is the request's only
// once the whole text was read as a request object: text that is no request is answered with null.
struct Request::Read {
  Json request;
  Json id;
  const OperationEntry* operation = nullptr;
  std::optional<Fault> fault;
};

Request::Request(std::unique_ptr<Read> read) : read_(std::move(read)) {}
Request::~Request() = default;
Request::Request(Request&&) noexcept = default;
Request& Request::operator=(Request&&) noexcept = default;

std::string_view Request::op() const { return read_ && read_->operation ? read_->operation->name : std::string_view(); }
bool Request::may_work_long() const { return read_ && read_->operation && read_->operation->work == Work::long_work; }

Object operation_fields(const Field& request, std::initializer_list<std::string_view> names) {
  std::vector<std::string_view> all = {"id", "op"};
  all.insert(all.end(), names);
  return request.object(std::span<const std::string_view>(all));
}

Service::Service(ServiceOptions options)
    : options_(std::move(options)), humanoids_(options_.limits.max_humanoids) {}

Request Service::read(std::string_view request_json) const {
  try {
    auto read = std::make_unique<Request::Read>();
    try {
      Json request = parse_within_limits(request_json, options_.limits);
      read->id = id_of(request);
      read->operation = &operation_of(request);
      read->request = std::move(request);
    } catch (const Fault& fault) {
      read->fault = fault;
    }
    return Request(std::move(read));
  } catch (...) {
    return Request(nullptr);  // answered as unrepliable
  }
}

Answer Service::answer(Request request, StreamHost* streams) {
  try {
    if (!request.read_) return {std::string(unrepliable), "", std::string(code_name(ErrorCode::internal))};
    Request::Read& read = *request.read_;
    Answer answer;
    if (read.operation) answer.op = read.operation->name;
    try {
      if (read.fault) throw *read.fault;
      Context context{options_, humanoids_, streams};
      answer.reply = success(read.id, *read.operation, Field(read.request, "$"), context);
      answer.outcome = "ok";
    } catch (const Fault& fault) {
      answer.reply = text_of(failure(read.id, fault));
      answer.outcome = code_name(fault.code);
    } catch (const std::exception& error) {
      answer.reply = text_of(failure(read.id, {ErrorCode::internal, joined("internal error: ", error.what()), std::nullopt}));
      answer.outcome = code_name(ErrorCode::internal);
    }
    return answer;
  } catch (...) {
    return {std::string(unrepliable), "", std::string(code_name(ErrorCode::internal))};
  }
}

std::string Service::overloaded(const Request& request, std::string_view why) const {
  try {
    const Json id = request.read_ ? request.read_->id : Json();
    return text_of(failure(id, {ErrorCode::overloaded, std::string(why), std::nullopt}));
  } catch (...) {
    return std::string(unrepliable);
  }
}

}  // namespace strider::protocol
