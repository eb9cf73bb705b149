#include "frame_coding.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdlib>

namespace strider::protocol::coding {
namespace {

constexpr double component_bound = 0.70710678118654752;  // the three smaller components of a unit quaternion
constexpr double component_steps = component_mask;
constexpr int max_rotation_order = 15;  // 4 bits
constexpr int max_root_order = 31;      // 5 bits
constexpr std::int64_t max_root_residual = (std::int64_t{1} << 31) - 1;
constexpr double max_root_steps = 4611686018427387904.0;  // 2^62

std::uint64_t zigzag(std::int64_t residual) {
  return residual >= 0 ? 2 * static_cast<std::uint64_t>(residual) : 2 * static_cast<std::uint64_t>(-(residual + 1)) + 1;
}

int code_bits(std::uint64_t value, int order) {
  return 2 * std::bit_width(value + (std::uint64_t{1} << order)) - 1 - order;
}

// The order that codes the three root residuals in the fewest bits.
int root_order(const std::array<std::uint64_t, 3>& values) {
  int best = 0;
  int best_bits = 1 << 30;
  for (int order = 0; order <= max_root_order; ++order) {
    int bits = 0;
    for (const std::uint64_t value : values) bits += code_bits(value, order);
    if (bits < best_bits) {
      best = order;
      best_bits = bits;
    }
  }
  return best;
}

// An order that codes `values` in close to the fewest bits, from how many there are of each bit
// width w: a value costs order + 1 bits when w <= order, else about 2 w - 1 - order.
int rotation_order(std::span<const std::uint32_t> values) {
  std::array<long, 33> of_width{};
  for (const std::uint32_t value : values) ++of_width[static_cast<std::size_t>(std::bit_width(value))];
  long narrower = of_width[0];  // values of width <= order
  long wider = 0;               // the others, and the sum of their 2 w - 1
  long wider_bits = 0;
  for (std::size_t w = 1; w < of_width.size(); ++w) {
    wider += of_width[w];
    wider_bits += of_width[w] * (2 * static_cast<long>(w) - 1);
  }
  int best = 0;
  long best_bits = wider_bits + narrower;
  for (int order = 1; order <= max_rotation_order; ++order) {
    const auto w = static_cast<std::size_t>(order);
    narrower += of_width[w];
    wider -= of_width[w];
    wider_bits -= of_width[w] * (2 * static_cast<long>(w) - 1);
    const long bits = narrower * (order + 1) + wider_bits - wider * order;
    if (bits < best_bits) {
      best = order;
      best_bits = bits;
    }
  }
  return best;
}

std::array<std::int32_t, 3> components_of(std::uint64_t word) {
  std::array<std::int32_t, 3> components{};
  for (std::size_t i = 0; i < 3; ++i) {
    components[i] = static_cast<std::int32_t>((word >> (2 + component_bits * i)) & component_mask);
  }
  return components;
}

void reset(JointTrack& track, std::uint64_t word) {
  track.largest = static_cast<std::uint8_t>(word & 3u);
  track.components.reset(components_of(word));
}

}  // namespace

char* put_rotation_word(char* at, std::uint64_t word) {
  for (int byte = 0; byte < 6; ++byte) *at++ = static_cast<char>(word >> (8 * byte));
  return at;
}

char* put_rotations_whole(char* at, std::span<JointTrack> tracks, std::span<const glm::dquat> rotations) {
  for (std::size_t j = 0; j < tracks.size(); ++j) {
    const std::uint64_t word = rotation_word(rotations[j]);
    reset(tracks[j], word);
    at = put_rotation_word(at, word);
  }
  return at;
}

std::uint64_t rotation_word(const glm::dquat& q) {
  const double c[4] = {q.w, q.x, q.y, q.z};
  int largest = 0;
  for (int i = 1; i < 4; ++i) {
    if (std::abs(c[i]) > std::abs(c[largest])) largest = i;
  }
  const double sign = c[largest] < 0.0 ? -1.0 : 1.0;
  std::uint64_t word = static_cast<std::uint64_t>(largest);
  int shift = 2;
  for (int i = 0; i < 4; ++i) {
    if (i == largest) continue;
    const double unit = std::clamp(sign * c[i] * (1.0 / component_bound), -1.0, 1.0);
    // Rounded to the nearest step by adding a half and truncating: the value is never negative,
    // and std::lround is a library call, most of a frame's cost in a crowd.
    word |= static_cast<std::uint64_t>((unit + 1.0) * (0.5 * component_steps) + 0.5) << shift;
    shift += component_bits;
  }
  return word;
}

std::array<std::int64_t, 3> root_steps(const glm::dvec3& translation) {
  std::array<std::int64_t, 3> steps{};
  for (int i = 0; i < 3; ++i) {
    const double scaled = std::clamp(translation[i] * root_steps_per_unit, -max_root_steps, max_root_steps);
    steps[static_cast<std::size_t>(i)] = static_cast<std::int64_t>(scaled < 0.0 ? scaled - 0.5 : scaled + 0.5);
  }
  return steps;
}

void BitWriter::put(std::uint64_t bits, int count) {
  pending_ |= (bits & ((std::uint64_t{1} << count) - 1)) << pending_bits_;
  pending_bits_ += count;
  while (pending_bits_ >= 8) {
    *at_++ = static_cast<char>(pending_);
    pending_ >>= 8;
    pending_bits_ -= 8;
  }
}

void BitWriter::put_code(std::uint64_t value, int order) {
  const std::uint64_t shifted = value + (std::uint64_t{1} << order);
  const int width = std::bit_width(shifted);
  put(std::uint64_t{1} << (width - 1 - order), width - order);  // width - 1 - order zeros, then a one
  put(shifted, width - 1);
}

char* BitWriter::finish() {
  if (pending_bits_ > 0) put(0, 8 - pending_bits_);
  return at_;
}

void put_root_delta(BitWriter& out, RootTrack& track, const std::array<std::int64_t, 3>& steps) {
  // Residuals in modular arithmetic, as the decoder adds them: a root far out is sent whole.
  std::array<std::int64_t, 3> residuals{};
  bool whole = track.known == 0;
  for (std::size_t i = 0; i < 3; ++i) {
    residuals[i] = static_cast<std::int64_t>(static_cast<std::uint64_t>(steps[i]) - static_cast<std::uint64_t>(track.predicted(i)));
    whole = whole || residuals[i] > max_root_residual || residuals[i] < -max_root_residual;
  }
  out.put(whole ? 1u : 0u, 1);
  if (whole) {
    for (const std::int64_t step : steps) {
      const auto bits = static_cast<std::uint64_t>(step);
      out.put(bits, 32);
      out.put(bits >> 32, 32);
    }
    track.reset(steps);
    return;
  }
  std::array<std::uint64_t, 3> values{};
  for (std::size_t i = 0; i < 3; ++i) values[i] = zigzag(residuals[i]);
  const int order = root_order(values);
  out.put(static_cast<std::uint64_t>(order), 5);
  for (const std::uint64_t value : values) out.put_code(value, order);
  track.push(steps);
}

void put_rotations_delta(BitWriter& out, std::span<JointTrack> tracks, std::span<const glm::dquat> rotations,
                         const SegmentScratch& scratch) {
  const std::size_t joints = tracks.size();
  bool any_whole = false;
  std::size_t residual_count = 0;
  for (std::size_t j = 0; j < joints; ++j) {
    const std::uint64_t word = rotation_word(rotations[j]);
    const auto largest = static_cast<std::uint8_t>(word & 3u);
    const std::array<std::int32_t, 3> components = components_of(word);
    JointTrack& track = tracks[j];
    const bool whole = track.components.known == 0 || largest != track.largest;
    scratch.whole[j] = whole ? 1 : 0;
    if (whole) {
      any_whole = true;
      reset(track, word);
      continue;
    }
    for (std::size_t i = 0; i < 3; ++i) {
      scratch.residuals[residual_count++] = static_cast<std::uint32_t>(zigzag(components[i] - track.components.predicted(i)));
    }
    track.components.push(components);
  }
  out.put(any_whole ? 1u : 0u, 1);
  if (any_whole) {
    for (std::size_t j = 0; j < joints; ++j) out.put(scratch.whole[j], 1);
  }
  const int order = rotation_order(scratch.residuals.first(residual_count));
  out.put(static_cast<std::uint64_t>(order), 4);
  std::size_t next_residual = 0;
  for (std::size_t j = 0; j < joints; ++j) {
    if (scratch.whole[j] != 0) {
      const JointTrack& track = tracks[j];
      std::uint64_t word = track.largest;
      for (std::size_t i = 0; i < 3; ++i) {
        word |= static_cast<std::uint64_t>(track.components.last[i]) << (2 + component_bits * i);
      }
      out.put(word, rotation_word_bits);
      continue;
    }
    for (int i = 0; i < 3; ++i) out.put_code(scratch.residuals[next_residual++], order);
  }
}

}  // namespace strider::protocol::coding
