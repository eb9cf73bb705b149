#pragma once
// The characters of binary frames (PROTOCOL.md, "Binary frames") and of delta frames ("Delta
// frames"), read after their common 32-byte header.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "strider/client/client.h"

namespace strider::client {

struct BinaryHeader {
  std::uint16_t version = 0;
  std::uint16_t flags = 0;
  std::uint32_t characters = 0;
};

// The header's fields, and the frame's stream, seq and time.
BinaryHeader read_binary_header(const std::string& bytes, Frame& frame);

// A binary (layout 1) frame's characters.
void read_binary_characters(const std::string& bytes, const BinaryHeader& header, Frame& frame);

// A stream of delta frames as far as it has been decoded: each character's last two root
// translations and rotation words, in the integers a keyframe carries.
class DeltaStream {
 public:
  // A keyframe's characters, and the stream from it on.
  DeltaStream(const std::string& bytes, const BinaryHeader& header, Frame& frame);
  // A delta frame's characters, against the frame decoded last: which must be the frame it names.
  void read_delta(const std::string& bytes, const BinaryHeader& header, Frame& frame);

 private:
  template <class Integer>
  struct Track {
    std::array<Integer, 3> last{};
    std::array<Integer, 3> before{};
    bool both = false;  // before is known too

    // In modular arithmetic: a hostile keyframe's root may be anywhere.
    Integer predicted(std::size_t i) const {
      using Unsigned = std::make_unsigned_t<Integer>;
      const auto twice = static_cast<Unsigned>(Unsigned{2} * static_cast<Unsigned>(last[i]));
      return both ? static_cast<Integer>(static_cast<Unsigned>(twice - static_cast<Unsigned>(before[i]))) : last[i];
    }
  };
  struct Joint {
    Track<std::int32_t> components;
    std::uint8_t largest = 0;
  };
  struct Character {
    Track<std::int64_t> root;
    std::vector<Joint> joints;
  };

  std::uint64_t seq_ = 0;
  std::vector<Character> characters_;
  std::vector<std::uint8_t> whole_;  // per joint of a segment: sent whole
};

}  // namespace strider::client
