// The client's decoder of stream frames, on every input both as a binary frame and as a JSON frame
// event, each with whole poses and with the header only; and, cut before each "STRF" after its
// first bytes, as a sequence of binary frames to one decoder (delta frames against those before
// them). A frame it cannot read is refused with ConnectionError or a JSON exception; anything else
// escaping it is a finding.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>

#include "finding.h"
#include "strider/client/client.h"

namespace {

using strider::client::ConnectionError;
using strider::client::decode_frame;
using strider::client::Frame;
using strider::client::FrameDecoder;
using strider::client::FrameDecoding;

std::optional<Frame> decoded(FrameDecoder& decoder, const std::string& message, bool binary, FrameDecoding decoding) {
  try {
    return decoder.decode(message, binary, decoding);
  } catch (const ConnectionError&) {
  } catch (const nlohmann::json::exception&) {
  }
  return std::nullopt;
}

std::optional<Frame> decoded(const std::string& message, bool binary, FrameDecoding decoding) {
  FrameDecoder fresh;
  return decoded(fresh, message, binary, decoding);
}

void decode_in_sequence(const std::string& messages) {
  FrameDecoder decoder;
  std::size_t begin = 0;
  while (begin < messages.size()) {
    const std::size_t end = std::min(messages.find("STRF", begin + 4), messages.size());
    decoded(decoder, messages.substr(begin, end - begin), true, FrameDecoding::poses);
    begin = end;
  }
}

bool same_header(const Frame& a, const Frame& b) {
  return a.stream == b.stream && a.seq == b.seq && std::memcmp(&a.time, &b.time, sizeof a.time) == 0;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string message(reinterpret_cast<const char*>(data), size);
  const auto poses = decoded(message, true, FrameDecoding::poses);
  const auto header = decoded(message, true, FrameDecoding::header);
  if (poses && !(header && same_header(*poses, *header))) {
    strider::fuzz::finding("a binary frame's header decodes otherwise alone");
  }
  decoded(message, false, FrameDecoding::poses);
  decoded(message, false, FrameDecoding::header);
  decode_in_sequence(message);
  return 0;
}
