#include "binary_frames.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <span>

namespace strider::client {
namespace {

constexpr std::size_t header_bytes = 32;
constexpr std::size_t vec3_bytes = 12;
constexpr std::size_t rotation_bytes = 6;
constexpr std::size_t contacts_bytes = 4 * vec3_bytes + 1;
constexpr std::uint16_t flag_positions = 1;
constexpr std::uint16_t flag_contacts = 2;
constexpr std::uint16_t flag_keyframe = 4;
constexpr int component_bits = 15;
constexpr std::int32_t component_mask = (1 << component_bits) - 1;
constexpr int rotation_word_bits = 2 + 3 * component_bits;
constexpr double root_steps_per_unit = 65536.0;

template <class T>
T read_at(const std::string& bytes, std::size_t& at) {
  if (at + sizeof(T) > bytes.size()) throw ConnectionError("a binary frame ends early");
  T value;
  std::memcpy(&value, bytes.data() + at, sizeof value);
  at += sizeof value;
  return value;
}

// Refuses a count read from a frame unless that many items of at least `item_bytes` each fit in the
// bytes left after `at`: a frame of a few bytes cannot claim billions of characters to be allocated.
void check_fits(const std::string& bytes, std::size_t at, std::uint64_t count, std::size_t item_bytes) {
  if (count > (bytes.size() - at) / item_bytes) throw ConnectionError("a binary frame ends early");
}

Vec3 read_vec3(const std::string& bytes, std::size_t& at) {
  Vec3 v{};
  for (double& c : v) c = read_at<float>(bytes, at);
  return v;
}

// Smallest three: the index of the largest component in bits 0-1, the others 15 bits each.
Quat rotation_of(std::uint64_t word) {
  const auto largest = static_cast<std::size_t>(word & 3u);
  Quat q{};
  double sum = 0.0;
  int shift = 2;
  for (std::size_t i = 0; i < 4; ++i) {
    if (i == largest) continue;
    q[i] = (static_cast<double>((word >> shift) & component_mask) / component_mask * 2.0 - 1.0) * std::sqrt(0.5);
    sum += q[i] * q[i];
    shift += component_bits;
  }
  q[largest] = std::sqrt(std::max(0.0, 1.0 - sum));
  return q;
}

std::uint64_t read_word(const std::string& bytes, std::size_t& at) {
  if (at + rotation_bytes > bytes.size()) throw ConnectionError("a binary frame ends early");
  std::uint64_t word = 0;
  for (std::size_t i = 0; i < rotation_bytes; ++i) word |= std::uint64_t{static_cast<unsigned char>(bytes[at + i])} << (8 * i);
  at += rotation_bytes;
  return word;
}

// Reads bits least significant first, from a byte on to the end of the frame.
class BitReader {
 public:
  BitReader(const std::string& bytes, std::size_t at) : bytes_(bytes), at_(at) {}

  std::uint64_t get(int count) {  // count <= 56
    while (buffered_ < count) {
      if (at_ >= bytes_.size()) throw ConnectionError("a delta frame ends early");
      buffer_ |= std::uint64_t{static_cast<unsigned char>(bytes_[at_++])} << buffered_;
      buffered_ += 8;
    }
    const std::uint64_t value = buffer_ & ((std::uint64_t{1} << count) - 1);
    buffer_ >>= count;
    buffered_ -= count;
    return value;
  }

  // Exponential-Golomb of order `order`: zeros, a one, then as many low bits and `order` more.
  std::uint64_t get_code(int order) {
    int zeros = 0;
    while (get(1) == 0) {
      if (++zeros + order > 56) throw ConnectionError("a delta frame's code is too long");
    }
    const int low_bits = zeros + order;
    const std::uint64_t shifted = (std::uint64_t{1} << low_bits) | get(low_bits);
    return shifted - (std::uint64_t{1} << order);
  }

  std::int64_t get_residual(int order) {
    const std::uint64_t value = get_code(order);
    return static_cast<std::int64_t>(value >> 1) ^ -static_cast<std::int64_t>(value & 1u);
  }

  // The byte after the last one read from: the padding of a segment's last byte is skipped.
  std::size_t finish() const { return at_; }

 private:
  const std::string& bytes_;
  std::size_t at_;
  std::uint64_t buffer_ = 0;
  int buffered_ = 0;
};

std::array<std::int32_t, 3> components_of(std::uint64_t word) {
  std::array<std::int32_t, 3> components{};
  for (std::size_t i = 0; i < 3; ++i) {
    components[i] = static_cast<std::int32_t>((word >> (2 + component_bits * i)) & component_mask);
  }
  return components;
}

std::uint64_t word_of(std::uint8_t largest, const std::array<std::int32_t, 3>& components) {
  std::uint64_t word = largest;
  for (std::size_t i = 0; i < 3; ++i) word |= static_cast<std::uint64_t>(components[i]) << (2 + component_bits * i);
  return word;
}

Vec3 root_of(const std::array<std::int64_t, 3>& steps) {
  return {static_cast<double>(steps[0]) / root_steps_per_unit, static_cast<double>(steps[1]) / root_steps_per_unit,
          static_cast<double>(steps[2]) / root_steps_per_unit};
}

}  // namespace

BinaryHeader read_binary_header(const std::string& bytes, Frame& frame) {
  if (bytes.size() < header_bytes || bytes.compare(0, 4, "STRF") != 0) throw ConnectionError("not a binary frame");
  std::size_t at = 4;
  BinaryHeader header;
  header.version = read_at<std::uint16_t>(bytes, at);
  if (header.version != 1 && header.version != 2) throw ConnectionError("a binary frame of an unknown layout version");
  header.flags = read_at<std::uint16_t>(bytes, at);
  frame.stream = read_at<std::uint32_t>(bytes, at);
  header.characters = read_at<std::uint32_t>(bytes, at);
  frame.seq = read_at<std::uint64_t>(bytes, at);
  frame.time = read_at<double>(bytes, at);
  if (header.version == 2 && (header.flags & ~flag_keyframe) != 0) throw ConnectionError("a delta frame with positions");
  return header;
}

void read_binary_characters(const std::string& bytes, const BinaryHeader& header, Frame& frame) {
  const bool positions = (header.flags & flag_positions) != 0;
  const bool contacts = (header.flags & flag_contacts) != 0;
  std::size_t at = header_bytes;
  check_fits(bytes, at, header.characters, 2 + vec3_bytes + (contacts ? contacts_bytes : 0));
  frame.characters.resize(header.characters);
  for (CharacterPose& character : frame.characters) {
    const auto joints = read_at<std::uint16_t>(bytes, at);
    character.root = read_vec3(bytes, at);
    check_fits(bytes, at, joints, rotation_bytes + (positions ? vec3_bytes : 0));
    character.rotations.resize(joints);
    for (Quat& rotation : character.rotations) rotation = rotation_of(read_word(bytes, at));
    if (positions) {
      character.positions.resize(joints);
      for (Vec3& position : character.positions) position = read_vec3(bytes, at);
    }
    if (contacts) {
      character.contacts.resize(4);
      for (Contact& contact : character.contacts) contact.point = read_vec3(bytes, at);
      const auto down = read_at<std::uint8_t>(bytes, at);
      for (std::size_t i = 0; i < 4; ++i) character.contacts[i].down = (down >> i) & 1u;
    }
  }
}

DeltaStream::DeltaStream(const std::string& bytes, const BinaryHeader& header, Frame& frame) : seq_(frame.seq) {
  if ((header.flags & flag_keyframe) == 0) throw ConnectionError("a delta frame before its stream's keyframe");
  constexpr std::size_t root_bytes = 3 * sizeof(std::int64_t);
  std::size_t at = header_bytes;
  check_fits(bytes, at, header.characters, 2 + root_bytes + rotation_bytes);
  characters_.resize(header.characters);
  frame.characters.resize(header.characters);
  for (std::size_t c = 0; c < characters_.size(); ++c) {
    Character& character = characters_[c];
    CharacterPose& pose = frame.characters[c];
    const auto joints = read_at<std::uint16_t>(bytes, at);
    if (joints == 0) throw ConnectionError("a delta frame's character has no joints");
    for (std::int64_t& step : character.root.last) step = read_at<std::int64_t>(bytes, at);
    pose.root = root_of(character.root.last);
    check_fits(bytes, at, joints, rotation_bytes);
    character.joints.resize(joints);
    pose.rotations.resize(joints);
    for (std::size_t j = 0; j < joints; ++j) {
      const std::uint64_t word = read_word(bytes, at);
      character.joints[j].largest = static_cast<std::uint8_t>(word & 3u);
      character.joints[j].components.last = components_of(word);
      pose.rotations[j] = rotation_of(word);
    }
  }
}

void DeltaStream::read_delta(const std::string& bytes, const BinaryHeader& header, Frame& frame) {
  std::size_t at = header_bytes;
  if (read_at<std::uint64_t>(bytes, at) != seq_ || header.characters != characters_.size()) {
    throw ConnectionError("a delta frame against another frame than the last one decoded");
  }
  frame.characters.resize(characters_.size());
  // Segments: the root translation and rotation, then the other rotations; each ends on a byte.
  const auto read_rotations = [&](BitReader& bits, std::span<Joint> joints) {
    std::vector<std::uint8_t>& whole = whole_;
    whole.assign(joints.size(), 0);
    if (bits.get(1) != 0) {
      for (std::size_t j = 0; j < joints.size(); ++j) whole[j] = static_cast<std::uint8_t>(bits.get(1));
    }
    const int order = static_cast<int>(bits.get(4));
    for (std::size_t j = 0; j < joints.size(); ++j) {
      Joint& joint = joints[j];
      if (whole[j]) {
        const std::uint64_t word = bits.get(rotation_word_bits);
        joint.largest = static_cast<std::uint8_t>(word & 3u);
        joint.components.last = components_of(word);
        joint.components.both = false;
        continue;
      }
      std::array<std::int32_t, 3> components{};
      for (std::size_t i = 0; i < 3; ++i) {
        const std::int64_t value = joint.components.predicted(i) + bits.get_residual(order);
        if (value < 0 || value > component_mask) throw ConnectionError("a delta frame's rotation is out of range");
        components[i] = static_cast<std::int32_t>(value);
      }
      joint.components.before = joint.components.last;
      joint.components.last = components;
      joint.components.both = true;
    }
  };
  for (std::size_t c = 0; c < characters_.size(); ++c) {
    Character& character = characters_[c];
    BitReader root_bits(bytes, at);
    std::array<std::int64_t, 3> steps{};
    const bool whole = root_bits.get(1) != 0;
    const int order = whole ? 0 : static_cast<int>(root_bits.get(5));
    for (std::size_t i = 0; i < 3; ++i) {
      if (whole) {
        const std::uint64_t low = root_bits.get(32);
        steps[i] = static_cast<std::int64_t>(low | (root_bits.get(32) << 32));
        continue;
      }
      const auto residual = static_cast<std::uint64_t>(root_bits.get_residual(order));
      steps[i] = static_cast<std::int64_t>(static_cast<std::uint64_t>(character.root.predicted(i)) + residual);
    }
    character.root.before = character.root.last;
    character.root.last = steps;
    character.root.both = !whole;
    read_rotations(root_bits, std::span(character.joints).first(1));
    BitReader rest_bits(bytes, root_bits.finish());
    read_rotations(rest_bits, std::span(character.joints).subspan(1));
    at = rest_bits.finish();
    CharacterPose& pose = frame.characters[c];
    pose.root = root_of(steps);
    pose.rotations.resize(character.joints.size());
    for (std::size_t j = 0; j < character.joints.size(); ++j) {
      pose.rotations[j] = rotation_of(word_of(character.joints[j].largest, character.joints[j].components.last));
    }
  }
  seq_ = frame.seq;
}

}  // namespace strider::client
