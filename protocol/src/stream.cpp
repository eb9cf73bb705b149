#include "strider/protocol/stream.h"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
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

// Binary frames (PROTOCOL.md, "Binary frames").
constexpr char binary_magic[4] = {'S', 'T', 'R', 'F'};
constexpr std::uint16_t binary_version = 1;
constexpr std::uint16_t flag_positions = 1;
constexpr std::uint16_t flag_contacts = 2;  // set with positions: a walk's frames carry its contacts
constexpr std::size_t contact_bytes = 4 * 12 + 1;  // four points and which are down
constexpr std::size_t binary_header_bytes = 32;
constexpr std::size_t rotation_bytes = 6;
constexpr double component_bound = 0.70710678118654752;  // the three smaller components of a unit quaternion
constexpr double component_steps = 32767.0;              // 15 bits each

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

// "Smallest three": the index of the largest component in 2 bits and the other three, in w x y z
// order, in 15 bits each; the largest is made positive (q and -q are one rotation) and recovered
// from the unit length.
char* put_rotation(char* at, const glm::dquat& q) {
  const double c[4] = {q.w, q.x, q.y, q.z};
  int largest = 0;
  for (int i = 1; i < 4; ++i) {
    if (std::abs(c[i]) > std::abs(c[largest])) largest = i;
  }
  const double sign = c[largest] < 0.0 ? -1.0 : 1.0;
  std::uint64_t bits = static_cast<std::uint64_t>(largest);
  int shift = 2;
  for (int i = 0; i < 4; ++i) {
    if (i == largest) continue;
    const double unit = std::clamp(sign * c[i] * (1.0 / component_bound), -1.0, 1.0);
    // Rounded to the nearest step by adding a half and truncating: the value is never negative,
    // and std::lround is a library call, most of a frame's cost in a crowd.
    bits |= static_cast<std::uint64_t>((unit + 1.0) * (0.5 * component_steps) + 0.5) << shift;
    shift += 15;
  }
  for (std::size_t byte = 0; byte < rotation_bytes; ++byte) at[byte] = static_cast<char>(bits >> (8 * byte));
  return at + rotation_bytes;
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
  bytes += memory_of(sampled.local_rotations) + memory_of(pose.local_rotations);
  return bytes + memory_of(world.positions) + memory_of(world.orientations);
}

std::size_t WalkStream::memory_bytes() const {
  // A walk is made by make_shared: the object and the shared count, in one allocation.
  constexpr std::size_t shared_count_bytes = 2 * sizeof(long) + sizeof(void*);
  std::size_t bytes = memory_of(characters_) + memory_of(sample_source_);
  std::unordered_set<const motion::Walk*> walks;
  for (const Character& character : characters_) {
    bytes += character.memory_bytes();
    if (character.walk && walks.insert(character.walk.get()).second) {
      bytes += sizeof(motion::Walk) + shared_count_bytes + character.walk->memory_bytes();
    }
  }
  return bytes + (encoding_ == FrameEncoding::json ? json_bound_ : binary_size_);
}

WalkStream::WalkStream(std::vector<Character> characters, StreamTiming timing, FrameEncoding encoding, bool positions)
    : characters_(std::move(characters)), timing_(timing), encoding_(encoding), positions_(positions) {
  characters_changed();
}

void WalkStream::characters_changed() {
  std::unordered_map<std::string_view, std::size_t> first_of_walk;
  sample_source_.resize(characters_.size());
  for (std::size_t c = 0; c < characters_.size(); ++c) {
    sample_source_[c] = first_of_walk.emplace(characters_[c].walk_key, c).first->second;
  }
  json_bound_ = 128;
  binary_size_ = binary_header_bytes;
  for (const Character& character : characters_) {
    const std::size_t joints = character.pose.local_rotations.size();
    json_bound_ += 64 + json_number_bound * (3 + 4 * joints + (positions_ ? 3 * joints : 0));
    binary_size_ += 2 + 12 + rotation_bytes * joints + (positions_ ? 12 * joints + contact_bytes : 0);
    if (positions_) json_bound_ += 128 + json_number_bound * 12;
  }
}

WalkStream::~WalkStream() = default;
WalkStream::WalkStream(WalkStream&&) noexcept = default;
WalkStream& WalkStream::operator=(WalkStream&&) noexcept = default;

std::size_t WalkStream::character_count() const { return characters_.size(); }

void WalkStream::write_frame(std::uint32_t id, std::uint64_t frame, std::string& out) {
  const double time = time_of(frame);
  for (std::size_t c = 0; c < characters_.size(); ++c) {
    if (sample_source_[c] != c) continue;
    characters_[c].sample(time);
    encode_rotations(characters_[c]);
  }
  for (std::size_t c = 0; c < characters_.size(); ++c) place(characters_[c], characters_[sample_source_[c]]);
  if (encoding_ == FrameEncoding::json) {
    write_json(id, frame, out);
  } else {
    write_binary(id, frame, out);
  }
}

// A character's pose from its walk's or clip's sample: only the root moves, unless positions need it all.
void WalkStream::place(Character& character, const Character& source) {
  const motion::Pose& sampled = source.sampled;
  character.pose.root_translation = sampled.root_translation;
  if (positions_) {
    std::copy(sampled.local_rotations.begin(), sampled.local_rotations.end(), character.pose.local_rotations.begin());
  } else {
    character.pose.local_rotations[0] = sampled.local_rotations[0];
  }
  motion::place_on_ground(*character.skeleton, character.placement, character.pose);
  if (positions_) motion::forward_kinematics(*character.skeleton, character.pose, character.world);
}

// The rotations after the root's, as a frame carries them, into the walk's first character.
void WalkStream::encode_rotations(Character& source) const {
  const auto& rotations = source.sampled.local_rotations;
  std::string& encoded = source.encoded_rotations;
  if (encoding_ == FrameEncoding::json) {
    encoded.clear();
    const std::size_t bound = (rotations.size() - 1) * (8 + 4 * json_number_bound);
    if (encoded.capacity() < bound) encoded.reserve(bound);  // once: no frame allocates after the first
    for (std::size_t j = 1; j < rotations.size(); ++j) {
      encoded.push_back(',');
      append_rotation(encoded, rotations[j]);
    }
    return;
  }
  encoded.resize(rotation_bytes * (rotations.size() - 1));
  char* at = encoded.data();
  for (std::size_t j = 1; j < rotations.size(); ++j) at = put_rotation(at, rotations[j]);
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
    if (positions_) {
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
  char* at = out.data();
  at = std::copy(std::begin(binary_magic), std::end(binary_magic), at);
  at = put(at, binary_version);
  at = put(at, positions_ ? static_cast<std::uint16_t>(flag_positions | flag_contacts) : std::uint16_t{0});
  at = put(at, id);
  at = put(at, static_cast<std::uint32_t>(characters_.size()));
  at = put(at, frame);
  at = put(at, time_of(frame));
  for (std::size_t c = 0; c < characters_.size(); ++c) {
    const Character& character = characters_[c];
    const std::string& rotations = characters_[sample_source_[c]].encoded_rotations;
    at = put(at, static_cast<std::uint16_t>(character.pose.local_rotations.size()));
    at = put_vector(at, character.pose.root_translation);
    at = put_rotation(at, character.pose.local_rotations[0]);
    at = std::copy(rotations.begin(), rotations.end(), at);
    if (positions_) {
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
