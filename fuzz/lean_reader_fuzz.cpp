// The lean request reader against the general one, on one request text: both readers agree on the
// text (json_reader_agreement.h), and an ik.solve the lean reader takes is answered byte for byte as
// the general reader answers the same request (with an empty "pose", which only the general reader
// reads). A service of the default humanoid answers both.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "finding.h"
#include "json_reader_agreement.h"
#include "operations.h"
#include "strider/protocol/service.h"

namespace {

using namespace strider::protocol;

bool lean_ik_solve(const JsonDocument& document) {
  const std::uint32_t end = document.root().end;
  for (std::uint32_t i = JsonDocument::first_within(0); i < end; i = document.at(i).end) {
    const JsonDocument::Value& member = document.at(i);
    if (member.name == "op") return member.kind == JsonDocument::Kind::string && member.text == "ik.solve";
  }
  return false;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Service service;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const Limits limits;
  if (!testing::readers_agree(text, limits)) strider::fuzz::finding("the lean and general readers disagree", text);
  JsonDocument document;
  if (!document.read(text, limits) || !lean_ik_solve(document) || !read_lean_ik_solve(document)) return 0;
  const std::string general_request = testing::with_empty_pose(text);
  const Answer lean = service.answer(text);
  const Answer general = service.answer(general_request);
  if (lean.reply != general.reply || lean.outcome != general.outcome) {
    strider::fuzz::finding("the lean and general readers answer an ik.solve differently", lean.reply + "\n" + general.reply);
  }
  return 0;
}
