#pragma once
// The integers binary frames carry, and the coding of delta frames (PROTOCOL.md, "Binary frames",
// "Delta frames").
//
// A rotation is its "smallest three" word: the index of its largest component in 2 bits and the
// other three as 15-bit steps. A root translation is three integers of 2^-16 model units. A delta
// frame sends each of these integers as the residual of a prediction from the two frames before
// (2 last - before; the last alone after a keyframe or a reset), zigzag-mapped to unsigned and coded
// exponential-Golomb of an order chosen per segment. The coding is lossless against the integers, so
// a delta frame decodes to the integers its own pose quantises to, whatever frames came before.

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>

#include <glm/gtc/quaternion.hpp>
#include <glm/vec3.hpp>

namespace strider::protocol::coding {

constexpr double root_steps_per_unit = 65536.0;
constexpr int component_bits = 15;
constexpr std::uint32_t component_mask = (1u << component_bits) - 1;
constexpr int rotation_word_bits = 2 + 3 * component_bits;  // bit 47 is always 0

// The rotation's smallest-three word, in its low 47 bits.
std::uint64_t rotation_word(const glm::dquat& q);

// The word's 6 bytes, little-endian; where the next byte goes.
char* put_rotation_word(char* at, std::uint64_t word);

// The root translation in steps of 1 / root_steps_per_unit, each within +-2^62 steps (+-7e13 model
// units; a walk goes as far as its speed and the stream's frame numbers take it).
std::array<std::int64_t, 3> root_steps(const glm::dvec3& translation);

// Writes bits least significant first into bytes it is given room for.
class BitWriter {
 public:
  explicit BitWriter(char* at) : at_(at) {}
  void put(std::uint64_t bits, int count);  // the low `count` bits, count <= 56
  void put_code(std::uint64_t value, int order);  // exponential-Golomb, value + 2^order < 2^56
  char* finish();  // pads the last byte with zeros; where the next byte goes

 private:
  char* at_;
  std::uint64_t pending_ = 0;
  int pending_bits_ = 0;
};

// A value of N integers sent frame after frame: its last two values, when known.
template <class Integer, std::size_t N>
struct Track {
  std::array<Integer, N> last{};
  std::array<Integer, N> before{};
  std::uint8_t known = 0;  // of last and before: 0, 1 or 2

  // In modular arithmetic, as the decoder's: a root far out may take 2 last past the integer's range.
  Integer predicted(std::size_t i) const {
    using Unsigned = std::make_unsigned_t<Integer>;
    const auto twice = static_cast<Unsigned>(Unsigned{2} * static_cast<Unsigned>(last[i]));
    return known == 2 ? static_cast<Integer>(static_cast<Unsigned>(twice - static_cast<Unsigned>(before[i]))) : last[i];
  }
  void push(const std::array<Integer, N>& value) {
    before = last;
    last = value;
    known = known == 0 ? 1 : 2;
  }
  void reset(const std::array<Integer, N>& value) {
    last = value;
    known = 1;
  }
};

using RootTrack = Track<std::int64_t, 3>;

// A joint's rotation: its components' track, and which component its word leaves out.
struct JointTrack {
  Track<std::int32_t, 3> components;
  std::uint8_t largest = 0;
};

// A segment's scratch: per joint its zigzagged residuals and whether it is sent whole instead.
struct SegmentScratch {
  std::span<std::uint32_t> residuals;  // 3 per joint
  std::span<std::uint8_t> whole;       // 1 per joint
};

// The root translation `steps` against its track: a bit, set when it goes whole (its track knows
// no value, or a residual is 2^31 steps or more), then the 3 steps whole as 64 bits each, or an
// order in 5 bits and the residuals' codes. Updates the track.
void put_root_delta(BitWriter& out, RootTrack& track, const std::array<std::int64_t, 3>& steps);

// A keyframe's segment of rotations: each word whole, its track reset to it.
char* put_rotations_whole(char* at, std::span<JointTrack> tracks, std::span<const glm::dquat> rotations);

// A segment of rotations against their tracks: a joint whose track knows no value, or whose largest
// component changed, is sent whole; the others as residuals. Updates the tracks.
void put_rotations_delta(BitWriter& out, std::span<JointTrack> tracks, std::span<const glm::dquat> rotations,
                         const SegmentScratch& scratch);

}  // namespace strider::protocol::coding
