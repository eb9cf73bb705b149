#include "strider/documents/motion_document.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <functional>
#include <initializer_list>
#include <memory>
#include <set>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

namespace strider::documents {
namespace {

using json = nlohmann::json;
using motion::DistanceSpec;
using motion::EffectorSpec;
using motion::EulerTrackSpec;
using motion::KeyframedMotionSpec;
using motion::Limb;
using motion::PathSpec;
using motion::RotationTrack;
using motion::RotationTrackSpec;
using motion::Skeleton;
using motion::SwivelMode;
using motion::SwivelSpec;
using motion::TrajectorySpec;

constexpr const char* format_name = "strider-motion";
constexpr int format_version = 1;
constexpr int max_depth = 16;  // the format nests 7 deep; deeper text is no document of it
constexpr double unit_tolerance = 1e-6;  // RotationTrack's

constexpr std::array<std::pair<const char*, Limb>, 4> effector_names = {{
    {"left_ankle", Limb::left_leg},
    {"right_ankle", Limb::right_leg},
    {"left_wrist", Limb::left_arm},
    {"right_wrist", Limb::right_arm},
}};

const char* effector_name(Limb limb) {
  for (const auto& [name, named] : effector_names) {
    if (named == limb) return name;
  }
  return "";
}

// Thrown inside the reader, caught at its boundary: the first defect ends the reading.
struct Defect {
  DocumentError error;
};

[[noreturn]] void fail(std::string path, std::string message) { throw Defect{{std::move(path), std::move(message)}}; }

// Joins the parts: messages are built so, not with +, which GCC 12 misreads (-Wrestrict).
template <class... Parts>
std::string joined(const Parts&... parts) {
  std::string text;
  (text.append(std::string_view(parts)), ...);
  return text;
}

std::string in_quotes(std::string_view text) { return json(text).dump(); }

bool is_identifier(std::string_view key) {
  return !key.empty() && std::all_of(key.begin(), key.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
  });
}

std::string member(std::string_view path, std::string_view key) {
  if (is_identifier(key)) return joined(path, ".", key);
  return joined(path, "[", in_quotes(key), "]");
}

std::string element(std::string_view path, std::size_t index) {
  return joined(path, "[", std::to_string(index), "]");
}

std::string described(const json& value) {
  switch (value.type()) {
    case json::value_t::null: return "null";
    case json::value_t::boolean: return value.get<bool>() ? "true" : "false";
    case json::value_t::string: return joined("the string ", value.dump());
    case json::value_t::array: return joined("an array of ", std::to_string(value.size()));
    case json::value_t::object: return "an object";
    default: return joined("the number ", value.dump());
  }
}

std::string expected(std::string_view what, const json& value) {
  return joined("expected ", what, ", got ", described(value));
}

// The parser's message without its "[json.exception...] " prefix, in ASCII: it may quote the bytes it
// choked on, which need not be UTF-8.
std::string parser_message(std::string_view what) {
  const auto end = what.find("] ");
  std::string message(end == std::string_view::npos ? what : what.substr(end + 2));
  std::replace_if(message.begin(), message.end(), [](char c) { return static_cast<unsigned char>(c) >= 0x80; }, '?');
  return message;
}

// The number an out_of_range error quotes: "number overflow parsing '1e999'" gives 1e999.
std::string overflowing_number(std::string_view what) {
  const auto start = what.find('\'');
  const auto end = what.rfind('\'');
  return start < end ? std::string(what.substr(start + 1, end - start - 1)) : parser_message(what);
}

// Follows the parser through the text for what the parsed value cannot show: a field given twice (the
// value keeps the last) and nesting too deep; and where the parser stopped, for a number too large.
class ParseWatch {
 public:
  bool operator()(int depth, json::parse_event_t event, const json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start:
        if (depth >= max_depth) {
          fail(path(), joined("expected at most ", std::to_string(max_depth), " levels of nesting, got more"));
        }
        levels_.push_back({event == json::parse_event_t::array_start, 0, {}, {}});
        break;
      case json::parse_event_t::key:
        levels_.back().key = parsed.get<std::string>();
        if (!levels_.back().keys.insert(levels_.back().key).second) {
          fail(path(), joined("expected each field once, got ", in_quotes(levels_.back().key), " again"));
        }
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        levels_.pop_back();
        next_element();
        break;
      case json::parse_event_t::value:
        next_element();
        break;
    }
    return true;
  }

  // The value being read: "$", then a field or element per open object or array.
  std::string path() const {
    std::string path = "$";
    for (const Level& level : levels_) path = level.array ? element(path, level.index) : member(path, level.key);
    return path;
  }

 private:
  struct Level {
    bool array = false;
    std::size_t index = 0;       // arrays: the element being read
    std::string key;             // objects: the field being read
    std::set<std::string> keys;  // objects: the fields read so far
  };

  void next_element() {
    if (!levels_.empty() && levels_.back().array) ++levels_.back().index;
  }

  std::vector<Level> levels_;
};

json parse(std::string_view text) {
  if (text.size() > max_motion_document_bytes) {
    fail("$", joined("expected at most ", std::to_string(max_motion_document_bytes), " bytes, got ",
                     std::to_string(text.size())));
  }
  ParseWatch watch;
  const json::parser_callback_t callback = [&watch](int depth, json::parse_event_t event, json& parsed) {
    return watch(depth, event, parsed);
  };
  try {
    return json::parse(text.begin(), text.end(), callback);
  } catch (const json::parse_error& error) {
    fail("$", joined("expected JSON, got malformed text at byte ", std::to_string(error.byte), " (",
                     parser_message(error.what()), ")"));
  } catch (const json::out_of_range& error) {  // the parser's only one: a number beyond a double
    fail(watch.path(),
         joined("expected a finite number, got ", overflowing_number(error.what()), ", which overflows a double"));
  }
}

// The fields of one JSON object. Unknown ones are rejected up front, so a misspelt optional field
// does not pass for a missing one.
class Fields {
 public:
  Fields(const json& value, std::string path, std::initializer_list<std::string_view> known)
      : value_(value), path_(std::move(path)) {
    if (!value.is_object()) fail(path_, expected("an object", value));
    for (const auto& [key, field] : value.items()) {
      if (std::find(known.begin(), known.end(), key) != known.end()) continue;
      std::string names;
      for (std::string_view name : known) names.append(names.empty() ? "" : ", ").append(in_quotes(name));
      fail(member(path_, key), joined("expected one of the fields ", names, ", got an unknown field"));
    }
  }

  const std::string& path() const { return path_; }
  std::string path_of(std::string_view key) const { return member(path_, key); }
  bool has(std::string_view key) const { return value_.contains(key); }
  const json& required(std::string_view key) const {
    if (!has(key)) fail(path_of(key), "expected this field, got none");
    return value_.at(key);
  }

 private:
  const json& value_;
  std::string path_;
};

// Within it, no curve of a document's numbers overflows a double, as one of Euler angles of 1e308 did.
constexpr double max_magnitude = 1e9;

double number(const json& value, const std::string& path) {
  // The parser has turned away numbers beyond a double, so every number here is finite.
  if (!value.is_number()) fail(path, expected("a number", value));
  const double number = value.get<double>();
  if (!(std::abs(number) <= max_magnitude)) fail(path, joined("expected a number within +-1e9, got ", value.dump()));
  return number;
}

double number_or(const Fields& fields, std::string_view key, double fallback) {
  return fields.has(key) ? number(fields.required(key), fields.path_of(key)) : fallback;
}

template <std::size_t N>
std::array<double, N> numbers(const json& value, const std::string& path) {
  const std::string what = joined("an array of ", std::to_string(N), " numbers");
  if (!value.is_array()) fail(path, expected(what, value));
  if (value.size() != N) fail(path, joined("expected ", what, ", got ", std::to_string(value.size())));
  std::array<double, N> result{};
  for (std::size_t i = 0; i < N; ++i) result[i] = number(value[i], element(path, i));
  return result;
}

glm::dvec3 point(const json& value, const std::string& path) {
  const auto [x, y, z] = numbers<3>(value, path);
  return {x, y, z};
}

glm::dquat unit_quaternion(const json& value, const std::string& path) {
  const auto [w, x, y, z] = numbers<4>(value, path);
  const glm::dquat q(w, x, y, z);
  const double length = glm::length(q);
  if (!(std::abs(length - 1.0) <= unit_tolerance)) {
    fail(path, joined("expected a unit quaternion [w, x, y, z] (length 1 within 1e-6), got one of length ",
                      json(length).dump()));
  }
  return q;
}

std::string string_of(const Fields& fields, std::string_view key, std::initializer_list<std::string_view> choices) {
  const json& value = fields.required(key);
  std::string names;
  for (std::string_view choice : choices) names.append(names.empty() ? "" : " or ").append(in_quotes(choice));
  if (!value.is_string() || std::find(choices.begin(), choices.end(), value.get<std::string>()) == choices.end()) {
    fail(fields.path_of(key), expected(names, value));
  }
  return value.get<std::string>();
}

const json& array_of(const Fields& fields, std::string_view key, std::string_view what, std::size_t at_least) {
  const json& value = fields.required(key);
  const std::string description = joined("an array of at least ", std::to_string(at_least), " ", what);
  if (!value.is_array()) fail(fields.path_of(key), expected(description, value));
  if (value.size() < at_least) {
    fail(fields.path_of(key), joined("expected ", description, ", got ", std::to_string(value.size())));
  }
  return value;
}

// "keys": [[time, value], ...], times strictly increasing.
template <class Value>
void read_keys(const Fields& fields, std::string_view what, std::vector<double>& times, std::vector<Value>& values,
               const std::function<Value(const json&, const std::string&)>& read_value) {
  const json& keys = array_of(fields, "keys", joined("keys [time, ", what, "]"), 2);
  const std::string keys_path = fields.path_of("keys");
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const std::string path = element(keys_path, i);
    const json& key = keys[i];
    const std::string shape = joined("a key [time, ", what, "]");
    if (!key.is_array()) fail(path, expected(shape, key));
    if (key.size() != 2) fail(path, joined("expected ", shape, ", got an array of ", std::to_string(key.size())));
    const double time = number(key[0], element(path, 0));
    if (i > 0 && !(time > times.back())) {
      fail(element(path, 0), joined("expected a time after the previous key's ", json(times.back()).dump(),
                                    ", got ", json(time).dump()));
    }
    times.push_back(time);
    values.push_back(read_value(key[1], element(path, 1)));
  }
}

PathSpec read_path(const json& value, const std::string& path) {
  const Fields fields(value, path, {"knots", "tension"});
  PathSpec spec;
  const json& knots = array_of(fields, "knots", "knots [x, y, z]", 2);
  for (std::size_t i = 0; i < knots.size(); ++i) {
    spec.knots.push_back(point(knots[i], element(fields.path_of("knots"), i)));
  }
  spec.tension = number_or(fields, "tension", 0.0);
  return spec;
}

DistanceSpec read_distance(const json& value, const std::string& path, DistanceSpec::Kind kind) {
  const bool velocity = kind == DistanceSpec::Kind::velocity;
  const Fields fields = velocity ? Fields(value, path, {"keys"}) : Fields(value, path, {"keys", "tension"});
  DistanceSpec spec;
  spec.kind = kind;
  read_keys<double>(fields, velocity ? "velocity" : "distance", spec.times, spec.values, number);
  spec.tension = number_or(fields, "tension", 0.0);
  return spec;
}

RotationTrackSpec read_rotations(const json& value, const std::string& path) {
  const Fields fields(value, path, {"keys", "interpolation"});
  RotationTrackSpec spec;
  read_keys<glm::dquat>(fields, "[w, x, y, z]", spec.times, spec.rotations, unit_quaternion);
  if (fields.has("interpolation")) {
    spec.interpolation = string_of(fields, "interpolation", {"slerp", "squad"}) == "slerp"
                             ? RotationTrack::Interpolation::slerp
                             : RotationTrack::Interpolation::squad;
  }
  return spec;
}

EulerTrackSpec read_euler(const json& value, const std::string& path) {
  const Fields fields(value, path, {"keys", "tension"});
  EulerTrackSpec spec;
  read_keys<glm::dvec3>(fields, "[x, y, z]", spec.times, spec.angles, point);
  spec.tension = number_or(fields, "tension", 0.0);
  return spec;
}

// The one field of `fields` among `a` and `b`.
std::string_view one_of(const Fields& fields, std::string_view a, std::string_view b) {
  if (fields.has(a) == fields.has(b)) {
    fail(fields.path(), joined("expected exactly one of the fields ", in_quotes(a), " and ", in_quotes(b), ", got ",
                               fields.has(a) ? "both" : "neither"));
  }
  return fields.has(a) ? a : b;
}

TrajectorySpec read_trajectory(const Fields& fields) {
  TrajectorySpec spec;
  spec.path = read_path(fields.required("path"), fields.path_of("path"));
  const std::string_view progress = one_of(fields, "distance", "velocity");
  spec.distance = read_distance(fields.required(progress), fields.path_of(progress),
                                progress == "velocity" ? DistanceSpec::Kind::velocity : DistanceSpec::Kind::distance);
  if (fields.has("orientation")) {
    spec.orientation = read_rotations(fields.required("orientation"), fields.path_of("orientation"));
  }
  return spec;
}

SwivelSpec read_swivel(const json& value, const std::string& path) {
  const Fields fields(value, path, {"mode", "pole", "angle"});
  const std::string mode = string_of(fields, "mode", {"automatic", "pole", "angle"});
  SwivelSpec spec;
  spec.mode = mode == "pole" ? SwivelMode::pole : mode == "angle" ? SwivelMode::angle : SwivelMode::automatic;
  for (std::string_view parameter : {"pole", "angle"}) {
    if (parameter != mode && fields.has(parameter)) {
      fail(fields.path_of(parameter),
           joined("expected no ", in_quotes(parameter), " with the mode ", in_quotes(mode), ", got one"));
    }
  }
  if (spec.mode == SwivelMode::pole) spec.pole = point(fields.required("pole"), fields.path_of("pole"));
  if (spec.mode == SwivelMode::angle) spec.angle = number(fields.required("angle"), fields.path_of("angle"));
  return spec;
}

// LimbChain and KeyframedMotion take shared skeletons; these checks use one only for the call, so it
// need not own.
motion::SharedSkeleton borrowed(const Skeleton& skeleton) {
  return motion::SharedSkeleton(motion::SharedSkeleton(), &skeleton);
}

std::map<Limb, EffectorSpec> read_effectors(const json& value, const std::string& path, const Skeleton& skeleton) {
  const Fields fields(value, path, {"left_ankle", "right_ankle", "left_wrist", "right_wrist"});
  std::map<Limb, EffectorSpec> effectors;
  for (const auto& [name, limb] : effector_names) {
    if (!fields.has(name)) continue;
    const Fields effector(fields.required(name), fields.path_of(name),
                          {"path", "distance", "velocity", "orientation", "swivel"});
    if (auto chain = motion::LimbChain::build(borrowed(skeleton), limb); !chain) {
      fail(effector.path(), joined("expected a limb of ", skeleton.name(), ", got ", chain.error()));
    }
    EffectorSpec spec;
    spec.trajectory = read_trajectory(effector);
    if (effector.has("swivel")) spec.swivel = read_swivel(effector.required("swivel"), effector.path_of("swivel"));
    effectors.emplace(limb, std::move(spec));
  }
  return effectors;
}

// The effector that solves each joint, or nullptr.
std::vector<const char*> solving_effectors(const Skeleton& skeleton, const std::map<Limb, EffectorSpec>& effectors) {
  std::vector<const char*> solved_by(skeleton.joint_count(), nullptr);
  for (const auto& [limb, effector] : effectors) {
    const motion::LimbChain chain = motion::LimbChain::build(borrowed(skeleton), limb).value();
    for (int joint : {chain.root_joint(), chain.middle_joint(), chain.end_joint()}) {
      solved_by[joint] = effector_name(limb);
    }
  }
  return solved_by;
}

motion::JointChannelSpec read_channel(const json& value, const std::string& path) {
  const Fields fields(value, path, {"euler", "rotation"});
  if (one_of(fields, "euler", "rotation") == "euler") {
    return read_euler(fields.required("euler"), fields.path_of("euler"));
  }
  return read_rotations(fields.required("rotation"), fields.path_of("rotation"));
}

void read_joints(const json& value, const std::string& path, const Skeleton& skeleton, KeyframedMotionSpec& spec) {
  if (!value.is_object()) fail(path, expected("an object", value));
  const std::vector<const char*> solved_by = solving_effectors(skeleton, spec.effectors);
  for (const auto& [name, channel] : value.items()) {
    const std::string channel_path = member(path, name);
    const auto joint = skeleton.find_joint(name);
    if (!joint) fail(channel_path, joined("expected a joint of ", skeleton.name(), ", got ", in_quotes(name)));
    if (solved_by[*joint]) {
      fail(channel_path,
           joined("expected a joint no effector solves, got one the ", solved_by[*joint], " effector solves"));
    }
    if (*joint == 0 && spec.pelvis && spec.pelvis->orientation) {
      fail(channel_path, "expected a joint the pelvis orientation does not set, got the root");
    }
    spec.joints.emplace(name, read_channel(channel, channel_path));
  }
}

void check_format(const Fields& fields) {
  const json& format = fields.required("format");
  if (format != format_name) fail(fields.path_of("format"), expected(in_quotes(format_name), format));
  const json& version = fields.required("version");
  if (version != format_version) fail(fields.path_of("version"), expected(std::to_string(format_version), version));
}

KeyframedMotionSpec read_document(const json& document, const Skeleton& skeleton) {
  const Fields fields(document, "$", {"format", "version", "duration", "pelvis", "effectors", "joints"});
  check_format(fields);
  KeyframedMotionSpec spec;
  spec.duration = number(fields.required("duration"), fields.path_of("duration"));
  if (!(spec.duration > 0.0)) {
    fail(fields.path_of("duration"), expected("a number of seconds > 0", fields.required("duration")));
  }
  if (fields.has("pelvis")) {
    spec.pelvis = read_trajectory(
        Fields(fields.required("pelvis"), fields.path_of("pelvis"), {"path", "distance", "velocity", "orientation"}));
  }
  if (fields.has("effectors")) {
    spec.effectors = read_effectors(fields.required("effectors"), fields.path_of("effectors"), skeleton);
  }
  if (fields.has("joints")) read_joints(fields.required("joints"), fields.path_of("joints"), skeleton, spec);
  // What is left for the curves themselves (a length that overflows, say) is found by building them.
  if (auto built = motion::KeyframedMotion::build(borrowed(skeleton), spec); !built) fail("$", built.error());
  return spec;
}

// Writing.

using ordered = nlohmann::ordered_json;

template <class Value, class ToJson>
ordered keys_json(const std::vector<double>& times, const std::vector<Value>& values, ToJson to_json) {
  ordered keys = ordered::array();
  for (std::size_t i = 0; i < times.size(); ++i) keys.push_back(ordered::array({times[i], to_json(values[i])}));
  return keys;
}

ordered vector_json(const glm::dvec3& v) { return ordered::array({v.x, v.y, v.z}); }
ordered quaternion_json(const glm::dquat& q) { return ordered::array({q.w, q.x, q.y, q.z}); }
ordered scalar_json(double value) { return value; }

ordered rotations_json(const RotationTrackSpec& spec) {
  return {{"keys", keys_json(spec.times, spec.rotations, quaternion_json)},
          {"interpolation", spec.interpolation == RotationTrack::Interpolation::slerp ? "slerp" : "squad"}};
}

void write_trajectory(const TrajectorySpec& spec, ordered& out) {
  ordered knots = ordered::array();
  for (const glm::dvec3& knot : spec.path.knots) knots.push_back(vector_json(knot));
  out["path"] = {{"knots", knots}, {"tension", spec.path.tension}};
  const bool velocity = spec.distance.kind == DistanceSpec::Kind::velocity;
  ordered& distance = out[velocity ? "velocity" : "distance"];
  distance["keys"] = keys_json(spec.distance.times, spec.distance.values, scalar_json);
  if (!velocity) distance["tension"] = spec.distance.tension;
  if (spec.orientation) out["orientation"] = rotations_json(*spec.orientation);
}

ordered swivel_json(const SwivelSpec& spec) {
  switch (spec.mode) {
    case SwivelMode::pole: return {{"mode", "pole"}, {"pole", vector_json(spec.pole)}};
    case SwivelMode::angle: return {{"mode", "angle"}, {"angle", spec.angle}};
    default: return {{"mode", "automatic"}};
  }
}

ordered channel_json(const motion::JointChannelSpec& channel) {
  if (const auto* euler = std::get_if<EulerTrackSpec>(&channel)) {
    return {{"euler", {{"keys", keys_json(euler->times, euler->angles, vector_json)}, {"tension", euler->tension}}}};
  }
  return {{"rotation", rotations_json(std::get<RotationTrackSpec>(channel))}};
}

ordered document_json(const KeyframedMotionSpec& spec) {
  ordered document = {{"format", format_name}, {"version", format_version}, {"duration", spec.duration}};
  if (spec.pelvis) write_trajectory(*spec.pelvis, document["pelvis"]);
  if (!spec.effectors.empty()) {
    ordered& effectors = document["effectors"];
    for (const auto& [limb, effector] : spec.effectors) {
      ordered& out = effectors[effector_name(limb)];
      write_trajectory(effector.trajectory, out);
      out["swivel"] = swivel_json(effector.swivel);
    }
  }
  if (!spec.joints.empty()) {
    ordered& joints = document["joints"];
    for (const auto& [name, channel] : spec.joints) joints[name] = channel_json(channel);
  }
  return document;
}

std::string inline_json(const ordered& value) {
  if (!value.is_array()) return value.dump();
  std::string text = "[";
  for (std::size_t i = 0; i < value.size(); ++i) text.append(i ? ", " : "").append(inline_json(value[i]));
  return text.append("]");
}

void layout(const ordered& value, std::size_t indent, std::string& out);

void layout_object(const ordered& object, std::size_t indent, std::string& out) {
  out.append("{\n");
  std::size_t i = 0;
  for (const auto& [key, field] : object.items()) {
    out.append(indent + 2, ' ').append(in_quotes(key)).append(": ");
    layout(field, indent + 2, out);
    out.append(++i < object.size() ? ",\n" : "\n");
  }
  out.append(indent, ' ').append("}");
}

void layout_rows(const ordered& array, std::size_t indent, std::string& out) {
  out.append("[\n");
  for (std::size_t i = 0; i < array.size(); ++i) {
    out.append(indent + 2, ' ').append(inline_json(array[i])).append(i + 1 < array.size() ? ",\n" : "\n");
  }
  out.append(indent, ' ').append("]");
}

// Objects a field a line; an array on one line, or, when it holds arrays (keys, knots), one element a
// line. No array of this format holds an object.
void layout(const ordered& value, std::size_t indent, std::string& out) {
  const auto is_array = [](const ordered& element) { return element.is_array(); };
  if (value.is_object()) {
    layout_object(value, indent, out);
  } else if (value.is_array() && std::any_of(value.begin(), value.end(), is_array)) {
    layout_rows(value, indent, out);
  } else {
    out.append(inline_json(value));
  }
}

}  // namespace

motion::Result<KeyframedMotionSpec, DocumentError> read_motion_document(std::string_view json_text,
                                                                        const Skeleton& skeleton) {
  try {
    return read_document(parse(json_text), skeleton);
  } catch (Defect& defect) {
    return std::move(defect.error);
  }
}

std::string write_motion_document(const KeyframedMotionSpec& spec) {
  std::string text;
  layout(document_json(spec), 0, text);
  return text.append("\n");
}

}  // namespace strider::documents
