#include "strider/protocol/service.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cstdint>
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

// The id as text_of writes it, without its printer for the ids requests usually have.
void append_id(std::string& reply, const Json& id) {
  if (id.is_null()) {
    reply.append("null");
  } else if (id.is_number_integer()) {
    std::array<char, 24> digits{};
    const auto end = id.is_number_unsigned() ? std::to_chars(digits.begin(), digits.end(), id.get<std::uint64_t>()).ptr
                                             : std::to_chars(digits.begin(), digits.end(), id.get<std::int64_t>()).ptr;
    reply.append(digits.data(), end);
  } else if (id.is_string()) {
    JsonText(reply).string(id.get_ref<const std::string&>());
  } else {
    reply.append(text_of(id));
  }
}

// {"id":...,"ok":true,"result":...}, the result that `write` writes.
template <class Write>
std::string success(const Json& id, Write write) {
  constexpr std::size_t usual_reply_bytes = 512;  // an ik.solve's, in one allocation
  std::string reply;
  reply.reserve(usual_reply_bytes);
  reply.append(R"({"id":)");
  append_id(reply, id);
  reply.append(R"(,"ok":true,"result":)");
  write(reply);
  reply.push_back('}');
  return reply;
}

std::string success(const Json& id, const OperationEntry& operation, const Field& request, Context& context) {
  return success(id, [&](std::string& reply) {
    if (operation.written) {
      JsonText result(reply);
      operation.written(request, context, result);
    } else {
      reply.append(text_of(operation.operation(request, context)));
    }
  });
}

const OperationEntry& operation_named(std::string_view name) {
  return *std::find_if(std::begin(operations), std::end(operations), [&](const OperationEntry& entry) { return entry.name == name; });
}

// The id of the lean reader's request at `index`, as the general reader reads it; none for an id it
// leaves to the general reader (a number with a fraction or exponent, whose printing differs).
std::optional<Json> lean_id(const JsonDocument& document, std::optional<std::uint32_t> index) {
  if (!index) return Json();
  const JsonDocument::Value& id = document.at(*index);
  switch (id.kind) {
    case JsonDocument::Kind::null: return Json();
    case JsonDocument::Kind::number: return id.integer ? std::optional<Json>(id.whole) : std::nullopt;
    case JsonDocument::Kind::string: return Json(std::string(id.text));
    default: return std::nullopt;
  }
}

}  // namespace

// The request's value and operation, or the fault that reading it met. The id is the request's only
// once the whole text was read as a request object: text that is no request is answered with null.
struct Request::Read {
  Json request;
  Json id;
  const OperationEntry* operation = nullptr;
  std::optional<Fault> fault;
  std::optional<LeanIkSolve> lean_ik;  // read by the lean reader; `request` is then empty
};

namespace {

// A request as the lean reader reads it (operations.h): its id, and the ik.solve.
struct LeanRequest {
  Json id;
  LeanIkSolve ik_solve;
};

// The request as the lean reader reads it, or none: for the general reader.
std::optional<LeanRequest> read_lean(std::string_view text, const Limits& limits) {
  if (text.size() > limits.max_message_bytes) return std::nullopt;
  thread_local JsonDocument document;
  if (!document.read(text, limits)) return std::nullopt;
  std::optional<std::uint32_t> id;
  std::optional<std::string_view> op;
  const std::uint32_t end = document.root().end;
  for (std::uint32_t i = JsonDocument::first_within(0); i < end; i = document.at(i).end) {
    const JsonDocument::Value& member = document.at(i);
    if (member.name == "id") id = i;
    if (member.name == "op" && member.kind == JsonDocument::Kind::string) op = member.text;
  }
  if (op != "ik.solve") return std::nullopt;
  auto id_value = lean_id(document, id);
  auto ik = read_lean_ik_solve(document);
  if (!id_value || !ik) return std::nullopt;
  return LeanRequest{std::move(*id_value), std::move(*ik)};
}

}  // namespace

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
    if (auto lean = read_lean(request_json, options_.limits)) {
      read->id = std::move(lean->id);
      read->lean_ik = std::move(lean->ik_solve);
      read->operation = &operation_named("ik.solve");
      return Request(std::move(read));
    }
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
      if (read.lean_ik) {
        answer.reply = success(read.id, [&](std::string& reply) {
          JsonText result(reply);
          ik_solve(*read.lean_ik, context, result);
        });
      } else {
        answer.reply = success(read.id, *read.operation, Field(read.request, "$"), context);
      }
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
