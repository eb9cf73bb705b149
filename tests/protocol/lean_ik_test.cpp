// ik.solve read by the lean reader answers as the general reader does, whose answer to the same
// request is had by adding an empty "pose" (json_reader_agreement.h).

#include <random>
#include <string>
#include <string_view>

#include <catch2/catch.hpp>

#include "json_reader_agreement.h"
#include "strider/protocol/service.h"

namespace {

using strider::protocol::testing::with_empty_pose;

void check_same_answer(strider::protocol::Service& service, std::string_view request) {
  INFO("request: " << request);
  const strider::protocol::Answer lean = service.answer(request);
  const strider::protocol::Answer general = service.answer(with_empty_pose(request));
  CHECK(lean.reply == general.reply);
  CHECK(lean.op == general.op);
  CHECK(lean.outcome == general.outcome);
}

}  // namespace

TEST_CASE("an ik.solve the lean reader reads is answered as the general reader answers it") {
  strider::protocol::Service service;
  for (const char* request : {
           R"({"op":"ik.solve","humanoid":"Little","chain":"left_arm","goal":{"kind":"position","position":[0.9,5.0,1.2]}})",
           R"({"id":7,"op":"ik.solve","humanoid":"Little","chain":"right_arm","goal":{"kind":"position","position":[-0.9,5.0,1.2]},"swivel":{"mode":"closest","angle":0.1}})",
           R"({"id":"a\u00e9\"\n","op":"ik.solve","humanoid":"Little","chain":"left_leg","goal":{"kind":"pose","frame":"world","position":[0.5,1.0,0.3],"orientation":[1,0,0,0]},"swivel":{"mode":"pole","pole":[0,2,10]}})",
           R"({"id":-12,"op":"ik.solve","humanoid":"Little","chain":"right_leg","goal":{"kind":"aim","frame":"chain_parent","position":[0.1,-2.0,0.3],"axis":[0,0,1],"target":[0,-2,5]},"swivel":{"mode":"automatic"},"options":{"limits":false}})",
           R"({"id":null,"op":"ik.solve","humanoid":"Little","chain":"left_arm","goal":{"kind":"position","position":[9,9,9]},"swivel":{"mode":"angle","angle":-1},"options":{"limits":true,"soften":0.05,"weight":0.5}})",
           R"({"op":"ik.solve","humanoid":"Little","chain":"left_arm","goal":{"kind":"position","position":[0.9,5.0,1.2]},"swivel":{"mode":"closest"}})",
           R"({"op":"ik.solve","humanoid":"Nobody","chain":"left_arm","goal":{"kind":"position","position":[0.9,5.0,1.2]}})",
           R"({"id":1.5,"op":"ik.solve","humanoid":"Little","chain":"left_arm","goal":{"kind":"position","position":[0.9,5.0,1.2]}})",
       }) {
    check_same_answer(service, request);
  }
}

TEST_CASE("an ik.solve with a field changed is answered by both readers alike") {
  strider::protocol::Service service;
  const std::string request =
      R"({"id":3,"op":"ik.solve","humanoid":"Little","chain":"left_arm","goal":{"kind":"pose","frame":"world","position":[0.9,5.0,1.2],"orientation":[0.5,0.5,0.5,0.5]},"swivel":{"mode":"closest","angle":0.25},"options":{"limits":true,"soften":0.01,"weight":1}})";
  // Values each field may take instead: valid ones, wrong types, out of range, unknown names.
  const std::vector<std::string> values = {
      "0", "-1", "1e9", "1e10", "0.5", "true", "null", "\"x\"", "\"left_arm\"", "\"pose\"", "\"aim\"", "\"position\"",
      "\"closest\"", "\"pole\"", "\"angle\"", "\"automatic\"", "\"chain_parent\"", "[]", "[1,2]", "[1,2,3]",
      "[0.5,0.5,0.5,0.5]", "[1,0,0,0,0]", "{}", R"({"kind":"position","position":[0,5,1]})", R"({"mode":"automatic"})"};
  std::mt19937 random(2026);
  for (int round = 0; round < 3000; ++round) {
    std::string changed = request;
    // Replace the value after a randomly chosen ':' up to the next ',' or '}' at the same depth.
    std::vector<std::size_t> colons;
    for (std::size_t i = 0; i < changed.size(); ++i) {
      if (changed[i] == ':') colons.push_back(i);
    }
    const std::size_t at = colons[random() % colons.size()] + 1;
    std::size_t end = at;
    int depth = 0;
    while (end < changed.size() && !(depth == 0 && (changed[end] == ',' || changed[end] == '}'))) {
      if (changed[end] == '[' || changed[end] == '{') ++depth;
      if (changed[end] == ']' || changed[end] == '}') --depth;
      ++end;
    }
    changed.replace(at, end - at, values[random() % values.size()]);
    check_same_answer(service, changed);
  }
}
