// JsonDocument, the lean reader of requests, against the general one (json_reader_agreement.h);
// neither reads what is not JSON.

#include "json_document.h"

#include <random>
#include <string>
#include <string_view>

#include <catch2/catch.hpp>

#include "json_reader_agreement.h"

namespace {

using strider::protocol::JsonDocument;
using strider::protocol::Limits;
using strider::protocol::testing::general_read;

void check_agreement(std::string_view text, const Limits& limits = {}) {
  INFO("text: " << text);
  CHECK(strider::protocol::testing::readers_agree(text, limits));
}

}  // namespace

TEST_CASE("the lean request reader reads what the general reader reads, to the same values") {
  for (const char* text : {
           R"({})",
           R"( {"op":"ik.solve"} )",
           R"({"op":"ik.solve","humanoid":"Little","chain":"left_arm","goal":{"kind":"position","position":[0.9,5.0,1.2]},"swivel":{"mode":"closest","angle":0.1}})",
           R"({"id":-0,"a":[-0.0,0,1,-1,1e2,1E+2,1.5e-3,9007199254740993,-9223372036854775808,9223372036854775807]})",
           R"({"a":[0.1,2.2250738585072014e-308,4.9e-324,1.7976931348623157e308]})",
           R"({"a":true,"b":false,"c":null,"d":[],"e":{},"f":[[[]]],"g":[{"h":[1,{"i":"j"}]}]})",
           R"({"s":"plain","t":"\"\\\/\b\f\n\r\t","u":"\u00e9\u4e2d\ud83d\ude00\u0000","\u006f\u0070":1})",
           "{\"utf8\":\"\xC3\xA9\xE4\xB8\xAD\xF0\x9F\x98\x80\xED\x9F\xBF\xEE\x80\x80\xF4\x8F\xBF\xBF\"}",
           "{\t\"a\"\r\n:\n1\t}",
       }) {
    check_agreement(text);
    JsonDocument document;
    CHECK(document.read(text, {}));
  }
}

TEST_CASE("the lean request reader refuses what is not a JSON object, or has a name twice") {
  for (const char* text : {
           "", " ", "[]", "1", "\"s\"", "null", "{", "}", "{\"a\"}", "{\"a\":}", "{\"a\":1,}", "{,}", "{\"a\":1 \"b\":2}",
           "{\"a\":01}", "{\"a\":1.}", "{\"a\":.5}", "{\"a\":-}", "{\"a\":1e}", "{\"a\":+1}", "{\"a\":0x10}",
           "{\"a\":tru}", "{\"a\":nul}", "{\"a\":True}", "{\"a\":NaN}", "{\"a\":Infinity}", "{\"a\":1e400}",
           "{\"a\":-1e400}", "{\"a\":\"\\x\"}", "{\"a\":\"\\u12\"}", "{\"a\":\"\\ud800\"}", "{\"a\":\"\\udc00\"}",
           "{\"a\":\"\\ud800\\u0041\"}", "{\"a\":\"\x01\"}", "{\"a\":\"\xC0\xAF\"}", "{\"a\":\"\xE0\x80\xAF\"}",
           "{\"a\":\"\xED\xA0\x80\"}", "{\"a\":\"\xF5\x80\x80\x80\"}", "{\"a\":\"\xF4\x90\x80\x80\"}", "{\"a\":\"\xC3\"}",
           "{\"a\":\"unterminated}", "{\"a\":1}x", "{\"a\":1}{}", "{\"a\":[1,2}", "{\"a\":1,\"a\":2}",
           "{\"a\":{\"b\":1,\"b\":1}}", "{\"\\u0061\":1,\"a\":2}", "{'a':1}", "{a:1}",
       }) {
    INFO("text: " << text);
    JsonDocument document;
    CHECK_FALSE(document.read(text, {}));
    check_agreement(text);
  }
}

TEST_CASE("the lean request reader keeps the request limits, leaving large objects to the general reader") {
  Limits limits;
  limits.max_request_depth = 3;
  limits.max_request_values = 6;
  JsonDocument document;
  CHECK(document.read(R"({"a":{"b":[1]}})", limits));
  CHECK_FALSE(document.read(R"({"a":{"b":[[1]]}})", limits));
  CHECK(document.read(R"({"a":[1,2,3,4]})", limits));
  CHECK_FALSE(document.read(R"({"a":[1,2,3,4,5]})", limits));
  std::string many = "{";
  for (int i = 0; i < 17; ++i) many += (i > 0 ? ",\"" : "\"") + std::to_string(i) + "\":" + std::to_string(i);
  many += "}";
  CHECK_FALSE(document.read(many, {}));
  check_agreement(many);
  // A whole number beyond an int64 (an unsigned or a double to the general reader), and one that
  // underflows to zero, are the general reader's too.
  for (const char* text : {R"({"a":9223372036854775808})", R"({"a":123456789012345678901234567890})", R"({"a":1e-400})"}) {
    INFO("text: " << text);
    CHECK_FALSE(document.read(text, {}));
    CHECK(general_read(text, {}));
  }
}

TEST_CASE("the lean and general request readers agree on mutated requests") {
  const std::string seeds[] = {
      R"({"id":7,"op":"ik.solve","humanoid":"Little","chain":"left_arm","goal":{"kind":"pose","position":[0.9,5.0,1.2],"orientation":[1,0,0,0]},"swivel":{"mode":"pole","pole":[0,1e1,-2.5]},"options":{"limits":true,"soften":0.01}})",
      R"({"id":"a\u00e9\"b","op":"pose.fk","rotations":{"l_shoulder":[0.99,-0.12,-0.03,0.03]},"euler":{"r_knee":[0.5,0,0]},"root":[0,0.9,0]})",
  };
  const std::string alphabet = "{}[]\":,\\u0123456789.eE+-tfnlrsa \t\n\x01\x80\xC3\xA9\xED\xF0";
  std::mt19937 random(12345);
  int lean_reads = 0;
  for (int round = 0; round < 20000; ++round) {
    std::string text = seeds[round % 2];
    const int edits = 1 + static_cast<int>(random() % 3);
    for (int e = 0; e < edits; ++e) {
      const std::size_t at = random() % (text.size() + 1);
      const char c = alphabet[random() % alphabet.size()];
      switch (random() % 3) {
        case 0: text.insert(at, 1, c); break;
        case 1: if (at < text.size()) text.erase(at, 1); break;
        default: if (at < text.size()) text[at] = c; break;
      }
    }
    JsonDocument document;
    if (document.read(text, {})) ++lean_reads;
    check_agreement(text);
  }
  CHECK(lean_reads > 1000);  // the mutations leave many requests readable
}
