// gait.stream, stream.update and stream.stop: streams of walking frames, kept by the connection.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "fault.h"
#include "motion_fields.h"
#include "operations.h"
#include "stream_character.h"
#include "walk_fields.h"

namespace strider::protocol {
namespace {

// Frame numbers stay where a double counts them exactly.
constexpr double max_frame_number = 9007199254740992.0;  // 2^53

std::uint64_t whole_number_of(const Field& field, double least) {
  const double value = field.number();
  if (!(value >= least && value <= max_frame_number && std::floor(value) == value)) {
    field.reject(joined("expected a whole number from ", Json(least).dump(), " to 2^53"));
  }
  return static_cast<std::uint64_t>(value);
}

// The stream a request names: not_found for a number no stream has (above 2^32 - 1 none has).
std::uint32_t stream_id_of(const Field& field) {
  const std::uint64_t id = whole_number_of(field, 0.0);
  if (id > std::numeric_limits<std::uint32_t>::max()) field.not_found(joined("no stream ", std::to_string(id), " on this connection"));
  return static_cast<std::uint32_t>(id);
}

StreamHost& host_of(Context& context) {
  if (context.streams == nullptr) fail(ErrorCode::bad_request, "streams are served only over a connection");
  return *context.streams;
}

constexpr std::array<std::pair<std::string_view, FrameEncoding>, 3> encoding_names = {
    {{"json", FrameEncoding::json}, {"binary", FrameEncoding::binary}, {"delta", FrameEncoding::delta}}};

std::string_view name_of(FrameEncoding encoding) {
  return std::find_if(encoding_names.begin(), encoding_names.end(), [&](const auto& named) { return named.second == encoding; })->first;
}

// A keyframe at least every this many delta frames: from one a frame to one every 60 s at 60 fps.
constexpr double max_keyframe_interval = 3600.0;

FrameLayout layout_of(const Object& fields) {
  FrameLayout layout;
  if (const auto field = fields.optional("encoding")) {
    const std::string& name = field->string();
    const auto named = std::find_if(encoding_names.begin(), encoding_names.end(), [&](const auto& entry) { return entry.first == name; });
    if (named == encoding_names.end()) field->reject("expected \"json\", \"binary\" or \"delta\"");
    layout.encoding = named->second;
  }
  layout.positions = fields.boolean_or("positions", false);
  const auto interval = fields.optional("keyframe_interval");
  if (layout.encoding != FrameEncoding::delta) {
    if (interval) interval->reject("is for delta frames");
    return layout;
  }
  if (layout.positions) fields.required("positions").reject("delta frames carry no positions: ask for binary frames");
  if (interval) {
    const std::uint64_t frames = whole_number_of(*interval, 1.0);
    if (frames > max_keyframe_interval) interval->reject("expected a whole number from 1 to 3600");
    layout.keyframe_interval = static_cast<std::uint32_t>(frames);
  }
  return layout;
}

motion::GroundPlacement placement_of(const Object& fields) {
  glm::dvec3 offset(0.0);
  if (const auto start = fields.optional("start")) {
    double xz[2] = {};
    start->numbers(xz);
    if (!(std::abs(xz[0]) <= max_coordinate && std::abs(xz[1]) <= max_coordinate)) {
      start->reject("expected coordinates within +-1e9");
    }
    offset = {xz[0], 0.0, xz[1]};
  }
  double heading = 0.0;
  if (const auto given = fields.optional("heading")) {
    heading = given->number();
    if (!(std::abs(heading) <= 1e6)) given->reject("expected radians within +-1e6");
  }
  return {offset, heading};
}

// What makes a character's walk: its humanoid and walk fields, not where it is put.
std::string walk_key_of(const Field& character) {
  Json walk = character.value();
  walk.erase("start");
  walk.erase("heading");
  return walk.dump();
}

// A character playing the clip `clip` names, looped, on its own humanoid or retargeted.
WalkStream::Character clip_character(const Object& fields, const Field& clip, const motion::SharedSkeleton& skeleton,
                                     std::string key, const motion::GroundPlacement& placement, Context& context) {
  motion::ClipPlayer player = player_of(clip_of(clip, context.humanoids), skeleton, clip);
  std::array<motion::FootPoints, 2> feet{};
  for (motion::FootSide side : {motion::FootSide::left, motion::FootSide::right}) {
    auto foot = motion::foot_points(*skeleton, side);
    if (!foot) fields.required("humanoid").reject(joined("a stream's character needs feet: ", foot.error()));
    feet[static_cast<std::size_t>(side)] = foot.value();
  }
  return {fields.required("humanoid").string(), placement, std::move(key), clip.string(), std::move(player), skeleton, feet};
}

std::vector<WalkStream::Character> characters_of(const Field& field, Context& context) {
  const Limits& limits = context.options.limits;
  const std::vector<Field> elements = field.elements();
  if (elements.empty()) field.reject("expected at least one character");
  if (elements.size() > limits.max_characters_per_stream) {
    fail(ErrorCode::limit_exceeded, joined(std::to_string(elements.size()), " characters are more than max_characters_per_stream (",
                                           std::to_string(limits.max_characters_per_stream), ")"));
  }
  std::vector<WalkStream::Character> characters;
  characters.reserve(elements.size());
  std::unordered_map<std::string, std::size_t> built;  // walk key -> the first character of that walk
  for (const Field& element : elements) {
    const Object fields =
        element.object({"humanoid", "gait", "from_standing", "stop_after", "path", "changes", "clip", "start", "heading"});
    const motion::SharedSkeleton skeleton = humanoid_of(fields, context.humanoids);
    const motion::GroundPlacement placement = placement_of(fields);
    std::string key = walk_key_of(element);
    if (const auto same = built.find(key); same != built.end()) {
      WalkStream::Character copy = characters[same->second];
      copy.placement = placement;
      characters.push_back(std::move(copy));
      continue;
    }
    built.emplace(key, characters.size());
    if (const auto clip = fields.optional("clip")) {
      fields.forbid({"gait", "from_standing", "stop_after", "path", "changes"}, "is for a walk, not a clip");
      characters.push_back(clip_character(fields, *clip, skeleton, std::move(key), placement, context));
      continue;
    }
    WalkSpec spec = walk_spec_of(fields, *skeleton, limits);
    if (spec.changes.size() > limits.max_gait_changes) {
      fail(ErrorCode::limit_exceeded, joined(element.path(), ": more gait changes than max_gait_changes (",
                                             std::to_string(limits.max_gait_changes), ")"));
    }
    motion::Walk walk = walk_of(skeleton, spec, element.path());
    characters.emplace_back(fields.required("humanoid").string(), placement, std::move(key), std::move(spec), std::move(walk));
  }
  return characters;
}

Json characters_json(const std::vector<WalkStream::Character>& characters) {
  Json list = Json::array();
  Json humanoids = Json::object();
  for (const WalkStream::Character& character : characters) {
    if (character.walk) {
      list.push_back({{"humanoid", character.humanoid}, {"gait", gait_json(character.spec.gait)}});
    } else {
      const motion::Clip& clip = character.clip->clip();
      list.push_back({{"humanoid", character.humanoid},
                      {"clip", {{"humanoid", character.clip_humanoid}, {"duration", clip.duration()}}}});
    }
    if (!humanoids.contains(character.humanoid)) {
      Json joints = Json::array();
      for (const std::string& name : character.skeleton->joint_names()) joints.push_back(name);
      humanoids[character.humanoid] = {{"joints", std::move(joints)}};
    }
  }
  return {{"characters", std::move(list)}, {"humanoids", std::move(humanoids)}};
}

Json totals_json(std::uint32_t id, const StreamTotals& totals) {
  return {{"stream", id},
          {"frames_sent", totals.frames_sent},
          {"frames_dropped", totals.frames_dropped},
          {"next_frame", totals.next_frame}};
}

}  // namespace

Json gait_stream(const Field& request, Context& context) {
  const Object fields =
      operation_fields(request, {"characters", "fps", "start_frame", "frames", "encoding", "positions", "keyframe_interval"});
  StreamHost& host = host_of(context);
  const Limits& limits = context.options.limits;
  if (host.stream_count() >= limits.max_streams_per_connection) {
    fail(ErrorCode::limit_exceeded, joined("the connection already has max_streams_per_connection (",
                                           std::to_string(limits.max_streams_per_connection), ") streams"));
  }
  StreamTiming timing;
  timing.fps = fps_of(fields, limits);
  if (const auto start = fields.optional("start_frame")) timing.first_frame = whole_number_of(*start, 0.0);
  if (const auto frames = fields.optional("frames")) timing.end_frame = timing.first_frame + whole_number_of(*frames, 1.0);
  const FrameLayout layout = layout_of(fields);
  std::vector<WalkStream::Character> characters = characters_of(fields.required("characters"), context);
  Json result = {{"stream", 0},
                 {"fps", timing.fps},
                 {"start_frame", timing.first_frame},
                 {"encoding", name_of(layout.encoding)},
                 {"positions", layout.positions}};
  if (layout.encoding == FrameEncoding::delta) result["keyframe_interval"] = layout.keyframe_interval;
  if (timing.end_frame) result["end_frame"] = *timing.end_frame;
  result.update(characters_json(characters));
  const auto id = host.start(std::make_unique<WalkStream>(std::move(characters), timing, layout));
  if (!id) fail(ErrorCode::overloaded, "the server's memory budget (max_memory_bytes) has no room for the stream; try again later");
  result["stream"] = *id;
  return result;
}

// The new gait takes over at the first heel strike at or after the stream's next frame (or after the
// step of an earlier change still taking over), blending over one step. The reply says from when, so
// that a client resuming the stream elsewhere can give the same change to gait.stream.
Json stream_update(const Field& request, Context& context) {
  const Object fields = operation_fields(request, {"stream", "gait", "character"});
  const Field stream = fields.required("stream");
  const std::uint32_t id = stream_id_of(stream);
  const auto running = host_of(context).find(id);
  if (!running) stream.not_found(joined("no stream ", std::to_string(id), " on this connection"));
  std::vector<WalkStream::Character>& characters = running->stream->characters();
  std::size_t first = 0;
  std::size_t end = characters.size();
  if (const auto character = fields.optional("character")) {
    first = whole_number_of(*character, 0.0);
    if (first >= characters.size()) character->reject(joined("the stream has ", std::to_string(characters.size()), " characters"));
    end = first + 1;
  }
  const Field gait_field = fields.required("gait");
  const Limits& limits = context.options.limits;
  const double now = running->stream->time_of(running->next_frame);
  // Every walk is built before any is replaced: a change one character cannot take changes none.
  // Characters of the same walk still share it after the change.
  struct Rebuilt {
    std::string key;
    WalkSpec spec;
    std::shared_ptr<const motion::Walk> walk;
  };
  std::vector<Rebuilt> rebuilt;
  std::unordered_map<std::string, std::size_t> built;  // the walk key before -> its rebuilt walk
  std::vector<std::size_t> walk_of_character;  // index in rebuilt, or no_walk for a clip
  constexpr std::size_t no_walk = static_cast<std::size_t>(-1);
  Json changes = Json::array();
  for (std::size_t c = first; c < end; ++c) {
    const WalkStream::Character& character = characters[c];
    if (!character.walk) {  // a clip has no gait: it keeps playing
      if (const auto given = fields.optional("character")) given->reject("the character plays a clip: it has no gait to change");
      walk_of_character.push_back(no_walk);
      continue;
    }
    if (character.spec.changes.size() >= limits.max_gait_changes) {
      fail(ErrorCode::limit_exceeded, joined("character ", std::to_string(c), " has had max_gait_changes (",
                                             std::to_string(limits.max_gait_changes), ") changes"));
    }
    auto same = built.find(character.walk_key);
    if (same == built.end()) {
      // The walk so far with the change after its own: as walk_of builds the spec with it, at the
      // cost of one gait's walk however many changes came before.
      WalkSpec spec = character.spec;
      spec.changes.push_back({std::max(now, character.walk->changes_from()),
                              gait_of(gait_field, character.skeleton->body_height())});
      auto walk = std::make_shared<const motion::Walk>(walk_with_change(*character.walk, spec.changes.back(), "$.gait"));
      const double time = spec.changes.back().time;
      std::string key = joined(character.walk_key, "\nchange at ", Json(time).dump(), ": ", gait_field.value().dump());
      same = built.emplace(character.walk_key, rebuilt.size()).first;
      rebuilt.push_back({std::move(key), std::move(spec), std::move(walk)});
    }
    walk_of_character.push_back(same->second);
    changes.push_back({{"character", c}, {"time", rebuilt[same->second].spec.changes.back().time}, {"gait", gait_field.value()}});
  }
  if (rebuilt.empty()) gait_field.reject("no character of the stream walks: clips have no gait to change");
  for (std::size_t c = first; c < end; ++c) {
    if (walk_of_character[c - first] == no_walk) continue;
    const Rebuilt& next = rebuilt[walk_of_character[c - first]];
    characters[c].walk_key = next.key;
    characters[c].spec = next.spec;
    characters[c].walk = next.walk;
  }
  running->stream->characters_changed();
  return {{"stream", id}, {"next_frame", running->next_frame}, {"changes", std::move(changes)}};
}

Json stream_stop(const Field& request, Context& context) {
  const Object fields = operation_fields(request, {"stream"});
  const Field stream = fields.required("stream");
  const std::uint32_t id = stream_id_of(stream);
  const auto totals = host_of(context).stop(id);
  if (!totals) stream.not_found(joined("no stream ", std::to_string(id), " on this connection"));
  return totals_json(id, *totals);
}

}  // namespace strider::protocol
