#include "strider/protocol/stream.h"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <span>
#include <cmath>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>
#include <unordered_map>
#include <unordered_set>

#include "stream_character.h"

namespace strider::protocol {
namespace {

static_assert(std::endian::native == std::endian::little, "binary frames are written as the host's little-endian bytes");

// JSON frames: coordinates and quaternion components to 6 decimals, trailing zeros trimmed.
constexpr double json_scale = 1e6;
constexpr int json_decimals = 6;
constexpr std::size_t json_number_bound = 24;  // characters of one number, its separator included

void append_number(std::string& out, double value) {
  char text[32];
  char* end = text;
  const double scaled = std::nearbyint(value * json_scale);
  if (!(std::abs(scaled) < 9e15)) {
    end = std::to_chars(text, text + sizeof text, value).ptr;
  } else {
    long long units = static_cast<long long>(scaled);
    if (units < 0) {
      *end++ = '-';
      units = -units;
    }
    const long long whole = units / 1000000;
    long long fraction = units % 1000000;
    end = std::to_chars(end, text + sizeof text, whole).ptr;
    if (fraction != 0) {
      *end++ = '.';
      char digits[json_decimals];
      for (int i = json_decimals - 1; i >= 0; --i, fraction /= 10) digits[i] = static_cast<char>('0' + fraction % 10);
      int kept = json_decimals;
      while (digits[kept - 1] == '0') --kept;
      end = std::copy(digits, digits + kept, end);
    }
  }
  out.append(text, end);
}

template <class Integer>
void append_integer(std::string& out, Integer value) {
  char text[24];
  out.append(text, std::to_chars(text, text + sizeof text, value).ptr);
}

// [a,b,...]: a vector's or a quaternion's components.
template <std::size_t N>
void append_numbers(std::string& out, const std::array<double, N>& numbers) {
  out.push_back('[');
  for (std::size_t i = 0; i < N; ++i) {
    if (i > 0) out.push_back(',');
    append_number(out, numbers[i]);
  }
  out.push_back(']');
}

void append_vector(std::string& out, const glm::dvec3& v) { append_numbers<3>(out, {v.x, v.y, v.z}); }
void append_rotation(std::string& out, const glm::dquat& q) { append_numbers<4>(out, {q.w, q.x, q.y, q.z}); }

// Binary frames (PROTOCOL.md, "Binary frames", "Delta frames").
constexpr char binary_magic[4] = {'S', 'T', 'R', 'F'};
constexpr std::uint16_t binary_version = 1;
constexpr std::uint16_t delta_version = 2;
constexpr std::uint16_t flag_positions = 1;
constexpr std::uint16_t flag_contacts = 2;  // set with positions: a walk's frames carry its contacts
constexpr std::uint16_t flag_keyframe = 4;  // a delta frame that is a keyframe
constexpr std::size_t contact_bytes = 4 * 12 + 1;  // four points and which are down
constexpr std::size_t binary_header_bytes = 32;
constexpr std::size_t rotation_bytes = 6;
// A delta character at most: a keyframe's, or the root and rotation codes at their longest.
constexpr std::size_t delta_character_bound = 48;
constexpr std::size_t delta_joint_bound = 16;

template <class Value>
char* put(char* at, Value value) {
  std::memcpy(at, &value, sizeof value);
  return at + sizeof value;
}

char* put_vector(char* at, const glm::dvec3& v) {
  at = put(at, static_cast<float>(v.x));
  at = put(at, static_cast<float>(v.y));
  return put(at, static_cast<float>(v.z));
}

char* put_rotation(char* at, const glm::dquat& q) { return coding::put_rotation_word(at, coding::rotation_word(q)); }

char* put_header(char* at, std::uint16_t version, int flags, std::uint32_t id, std::uint64_t frame, std::uint32_t characters,
                 double time) {
  at = std::copy(std::begin(binary_magic), std::end(binary_magic), at);
  at = put(at, version);
  at = put(at, static_cast<std::uint16_t>(flags));
  at = put(at, id);
  at = put(at, characters);
  at = put(at, frame);
  return put(at, time);
}

// What a string holds beyond the characters kept in the object itself.
std::size_t memory_of(const std::string& text) {
  static const std::size_t in_place = std::string().capacity();
  return text.capacity() > in_place ? text.capacity() + 1 : 0;
}

template <class Element>
std::size_t memory_of(const std::vector<Element>& elements) {
  return elements.capacity() * sizeof(Element);
}

}  // namespace

std::size_t WalkStream::Character::memory_bytes() const {
  std::size_t bytes = memory_of(humanoid) + memory_of(walk_key) + memory_of(clip_humanoid) + memory_of(encoded_rotations);
  bytes += memory_of(spec.changes) + (spec.path ? spec.path->memory_bytes() : 0);
  bytes += memory_of(sampled.local_rotations) + memory_of(pose.local_rotations) + memory_of(rotation_tracks);
  bytes += memory_of(rotation_residuals) + memory_of(rotations_whole);
  return bytes + memory_of(world.positions) + memory_of(world.orientations);
}

std::size_t WalkStream::memory_bytes() const {
  // A walk is made by make_shared: the object and the shared count, in one allocation.
  constexpr std::size_t shared_count_bytes = 2 * sizeof(long) + sizeof(void*);
  std::size_t bytes = memory_of(characters_) + memory_of(sample_source_) + memory_of(walk_sources_);
  std::unordered_set<const motion::Walk*> walks;
  for (const Character& character : characters_) {
    bytes += character.memory_bytes();
    if (character.walk && walks.insert(character.walk.get()).second) {
      bytes += sizeof(motion::Walk) + shared_count_bytes + character.walk->memory_bytes();
    }
  }
  return bytes + 2 * (layout_.encoding == FrameEncoding::json ? json_bound_ : binary_size_);
}

WalkStream::WalkStream(std::vector<Character> characters, StreamTiming timing, FrameLayout layout)
    : characters_(std::move(characters)), timing_(timing), layout_(layout) {
  characters_changed();
}

void WalkStream::characters_changed() {
  std::unordered_map<std::string_view, std::size_t> first_of_walk;
  sample_source_.resize(characters_.size());
  walk_sources_.clear();
  for (std::size_t c = 0; c < characters_.size(); ++c) {
    sample_source_[c] = first_of_walk.emplace(characters_[c].walk_key, c).first->second;
    if (sample_source_[c] == c) walk_sources_.push_back(c);
  }
  const bool positions = layout_.positions;
  json_bound_ = 128;
  binary_size_ = binary_header_bytes;
  for (std::size_t c = 0; c < characters_.size(); ++c) {
    Character& character = characters_[c];
    const std::size_t joints = character.pose.local_rotations.size();
    json_bound_ += 64 + json_number_bound * (3 + 4 * joints + (positions ? 3 * joints : 0));
    if (positions) json_bound_ += 128 + json_number_bound * 12;
    if (layout_.encoding == FrameEncoding::delta) {
      binary_size_ += delta_character_bound + delta_joint_bound * joints;  // and the base, in the header's bound
      const std::size_t rest = sample_source_[c] == c ? joints - 1 : 0;
      character.rotation_tracks.resize(rest);
      character.rotation_residuals.resize(3 * rest);
      character.rotations_whole.resize(rest);
    } else {
      binary_size_ += 2 + 12 + rotation_bytes * joints + (positions ? 12 * joints + contact_bytes : 0);
    }
  }
  if (layout_.encoding == FrameEncoding::delta) keyframe_next_ = true;  // the walks' shared tracks have changed
  ahead_of_.reset();  // made of the characters before
}

WalkStream::~WalkStream() = default;
WalkStream::WalkStream(WalkStream&&) noexcept = default;
WalkStream& WalkStream::operator=(WalkStream&&) noexcept = default;

std::size_t WalkStream::character_count() const { return characters_.size(); }

void WalkStream::write_frame(std::uint32_t id, std::uint64_t frame, std::string& out) {
  if (ahead_of_ == std::pair(id, frame)) {
    out.swap(ahead_);
    ahead_of_.reset();
    return;
  }
  forget_ahead();
  make_frame(id, frame, out, nullptr);
}

void WalkStream::write_ahead(std::uint32_t id, std::uint64_t frame, Workers& workers) {
  if (ahead_of_ == std::pair(id, frame)) return;
  forget_ahead();
  make_frame(id, frame, ahead_, &workers);
  ahead_of_ = {id, frame};
}

void WalkStream::forget_ahead() {
  if (!ahead_of_) return;
  ahead_of_.reset();
  keyframe_next_ = true;  // a delta frame's: the frame made ahead, its base, is not sent
}

// Each walk sampled and its rotations encoded, then each character placed, in pieces of
// `piece_size` (run by `workers` when given); then the frame.
void WalkStream::make_frame(std::uint32_t id, std::uint64_t frame, std::string& out, Workers* workers) {
  constexpr std::size_t piece_size = 32;  // walks: ≈ 0.2 ms, what a helper is waited for at most
  const auto in_pieces = [workers](std::size_t count, const auto& each) {
    const std::function<void(std::size_t)> piece = [&](std::size_t k) {
      for (std::size_t i = k * piece_size; i < std::min(count, (k + 1) * piece_size); ++i) each(i);
    };
    const std::size_t pieces = (count + piece_size - 1) / piece_size;
    if (workers != nullptr) return workers->run(pieces, piece);
    for (std::size_t k = 0; k < pieces; ++k) piece(k);
  };
  const bool keyframe = layout_.encoding == FrameEncoding::delta && keyframe_due();
  const double time = time_of(frame);
  in_pieces(walk_sources_.size(), [&](std::size_t i) {
    Character& source = characters_[walk_sources_[i]];
    source.sample(time);
    encode_rotations(source, keyframe);
  });
  in_pieces(characters_.size(), [&](std::size_t c) { place(characters_[c], characters_[sample_source_[c]]); });
  switch (layout_.encoding) {
    case FrameEncoding::json: return write_json(id, frame, out);
    case FrameEncoding::binary: return write_binary(id, frame, out);
    case FrameEncoding::delta: return write_delta(id, frame, keyframe, out);
  }
}

bool WalkStream::keyframe_due() const {
  return keyframe_next_ || frames_since_keyframe_ + 1 >= layout_.keyframe_interval;
}

// A character's pose from its walk's or clip's sample: only the root moves, unless positions need it all.
void WalkStream::place(Character& character, const Character& source) {
  const motion::Pose& sampled = source.sampled;
  character.pose.root_translation = sampled.root_translation;
  if (layout_.positions) {
    std::copy(sampled.local_rotations.begin(), sampled.local_rotations.end(), character.pose.local_rotations.begin());
  } else {
    character.pose.local_rotations[0] = sampled.local_rotations[0];
  }
  motion::place_on_ground(*character.skeleton, character.placement, character.pose);
  if (layout_.positions) motion::forward_kinematics(*character.skeleton, character.pose, character.world);
}

// The rotations after the root's, as a frame carries them, into the walk's first character.
void WalkStream::encode_rotations(Character& source, bool keyframe) const {
  const auto& rotations = source.sampled.local_rotations;
  std::string& encoded = source.encoded_rotations;
  if (layout_.encoding == FrameEncoding::json) {
    encoded.clear();
    const std::size_t bound = (rotations.size() - 1) * (8 + 4 * json_number_bound);
    if (encoded.capacity() < bound) encoded.reserve(bound);  // once: no frame allocates after the first
    for (std::size_t j = 1; j < rotations.size(); ++j) {
      encoded.push_back(',');
      append_rotation(encoded, rotations[j]);
    }
    return;
  }
  const std::span<const glm::dquat> rest(rotations.begin() + 1, rotations.end());
  if (layout_.encoding == FrameEncoding::binary) {
    encoded.resize(rotation_bytes * rest.size());
    char* at = encoded.data();
    for (const glm::dquat& rotation : rest) at = put_rotation(at, rotation);
    return;
  }
  encoded.resize(delta_joint_bound * rotations.size());
  char* end = nullptr;
  if (keyframe) {
    end = coding::put_rotations_whole(encoded.data(), source.rotation_tracks, rest);
  } else {
    coding::BitWriter bits(encoded.data());
    coding::put_rotations_delta(bits, source.rotation_tracks, rest, {source.rotation_residuals, source.rotations_whole});
    end = bits.finish();
  }
  encoded.resize(static_cast<std::size_t>(end - encoded.data()));
}

void WalkStream::write_json(std::uint32_t id, std::uint64_t frame, std::string& out) {
  out.clear();
  if (out.capacity() < json_bound_) out.reserve(json_bound_);
  out.append(R"({"event":"frame","stream":)");
  append_integer(out, id);
  out.append(R"(,"seq":)");
  append_integer(out, frame);
  out.append(R"(,"time":)");
  char text[32];
  out.append(text, std::to_chars(text, text + sizeof text, time_of(frame)).ptr);
  out.append(R"(,"characters":[)");
  for (std::size_t c = 0; c < characters_.size(); ++c) {
    const Character& character = characters_[c];
    if (c > 0) out.push_back(',');
    out.append(R"({"root":)");
    append_vector(out, character.pose.root_translation);
    out.append(R"(,"rotations":[)");
    append_rotation(out, character.pose.local_rotations[0]);
    out.append(characters_[sample_source_[c]].encoded_rotations);
    out.push_back(']');
    if (layout_.positions) {
      out.append(R"(,"positions":[)");
      for (std::size_t j = 0; j < character.world.positions.size(); ++j) {
        if (j > 0) out.push_back(',');
        append_vector(out, character.world.positions[j]);
      }
      out.push_back(']');
      const FrameContacts contacts =
          frame_contacts(character.feet, character.world, characters_[sample_source_[c]].contacts);
      out.append(R"(,"contacts":{)");
      for (std::size_t i = 0; i < contact_point_names.size(); ++i) {
        out.push_back('"');
        out.append(contact_point_names[i]);
        out.append(R"(":)");
        append_vector(out, contacts.points[i]);
        out.push_back(',');
      }
      out.append(R"("down":[)");
      bool first = true;
      for (std::size_t i = 0; i < contact_point_names.size(); ++i) {
        if (!contacts.down[i]) continue;
        if (!first) out.push_back(',');
        first = false;
        out.push_back('"');
        out.append(contact_point_names[i]);
        out.push_back('"');
      }
      out.append("]}");
    }
    out.push_back('}');
  }
  out.append("]}");
}

void WalkStream::write_binary(std::uint32_t id, std::uint64_t frame, std::string& out) {
  out.resize(binary_size_);
  const bool positions = layout_.positions;
  char* at = put_header(out.data(), binary_version, positions ? flag_positions | flag_contacts : 0, id, frame,
                        static_cast<std::uint32_t>(characters_.size()), time_of(frame));
  for (std::size_t c = 0; c < characters_.size(); ++c) {
    const Character& character = characters_[c];
    const std::string& rotations = characters_[sample_source_[c]].encoded_rotations;
    at = put(at, static_cast<std::uint16_t>(character.pose.local_rotations.size()));
    at = put_vector(at, character.pose.root_translation);
    at = put_rotation(at, character.pose.local_rotations[0]);
    at = std::copy(rotations.begin(), rotations.end(), at);
    if (positions) {
      for (const glm::dvec3& position : character.world.positions) at = put_vector(at, position);
      const FrameContacts contacts =
          frame_contacts(character.feet, character.world, characters_[sample_source_[c]].contacts);
      std::uint8_t down = 0;
      for (std::size_t i = 0; i < contacts.points.size(); ++i) {
        at = put_vector(at, contacts.points[i]);
        if (contacts.down[i]) down = static_cast<std::uint8_t>(down | (1u << i));
      }
      at = put(at, down);
    }
  }
}

// Each character: a keyframe's joint count, root steps and root rotation word, or the codes of its
// root translation and rotation; then its walk's other rotations, encoded once for the walk.
void WalkStream::write_delta(std::uint32_t id, std::uint64_t frame, bool keyframe, std::string& out) {
  out.resize(binary_size_);
  char* at = put_header(out.data(), delta_version, keyframe ? flag_keyframe : 0, id, frame,
                        static_cast<std::uint32_t>(characters_.size()), time_of(frame));
  if (!keyframe) at = put(at, last_frame_);
  for (std::size_t c = 0; c < characters_.size(); ++c) {
    Character& character = characters_[c];
    const std::array<std::int64_t, 3> steps = coding::root_steps(character.pose.root_translation);
    const std::span<const glm::dquat> root_rotation(character.pose.local_rotations.data(), 1);
    if (keyframe) {
      at = put(at, static_cast<std::uint16_t>(character.pose.local_rotations.size()));
      for (const std::int64_t step : steps) at = put(at, step);
      character.root_track.reset(steps);
      at = coding::put_rotations_whole(at, {&character.root_rotation_track, 1}, root_rotation);
    } else {
      coding::BitWriter bits(at);
      coding::put_root_delta(bits, character.root_track, steps);
      std::array<std::uint32_t, 3> residuals{};
      std::array<std::uint8_t, 1> whole{};
      coding::put_rotations_delta(bits, {&character.root_rotation_track, 1}, root_rotation, {residuals, whole});
      at = bits.finish();
    }
    const std::string& rotations = characters_[sample_source_[c]].encoded_rotations;
    at = std::copy(rotations.begin(), rotations.end(), at);
  }
  out.resize(static_cast<std::size_t>(at - out.data()));
  last_frame_ = frame;
  frames_since_keyframe_ = keyframe ? 0 : frames_since_keyframe_ + 1;
  keyframe_next_ = false;
}

std::string stream_closed_event(std::uint32_t id, std::string_view reason, const StreamTotals& totals) {
  std::string event = R"({"event":"stream.closed","stream":)";
  append_integer(event, id);
  event.append(R"(,"reason":")").append(reason).append(R"(","frames_sent":)");
  append_integer(event, totals.frames_sent);
  event.append(R"(,"frames_dropped":)");
  append_integer(event, totals.frames_dropped);
  event.append(R"(,"next_frame":)");
  append_integer(event, totals.next_frame);
  event.push_back('}');
  return event;
}

}  // namespace strider::protocol
