#include "gait_report_page.h"

#include <charconv>
#include <cmath>
#include <optional>

#include <nlohmann/json.hpp>

namespace strider::server {
namespace {

std::optional<int> hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return std::nullopt;
}

// application/x-www-form-urlencoded: '+' is a space, %XX a byte; a malformed escape stays as it is.
std::string decoded(std::string_view text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '+') {
      out += ' ';
    } else if (text[i] == '%' && i + 2 < text.size() && hex_digit(text[i + 1]) && hex_digit(text[i + 2])) {
      out += static_cast<char>(*hex_digit(text[i + 1]) * 16 + *hex_digit(text[i + 2]));
      i += 2;
    } else {
      out += text[i];
    }
  }
  return out;
}

}  // namespace

std::string gait_report_request(std::string_view query, std::string_view default_humanoid) {
  nlohmann::json request = {{"op", "gait.report"}, {"humanoid", std::string(default_humanoid)}, {"html", true}};
  nlohmann::json gait = nlohmann::json::object();
  while (!query.empty()) {
    const std::size_t amp = query.find('&');
    const std::string_view pair = query.substr(0, amp);
    query = amp == std::string_view::npos ? std::string_view() : query.substr(amp + 1);
    if (pair.empty()) continue;
    const std::size_t equals = pair.find('=');
    const std::string key = decoded(pair.substr(0, equals));
    const std::string value = equals == std::string_view::npos ? std::string() : decoded(pair.substr(equals + 1));
    if (key == "humanoid") {
      request["humanoid"] = value;
      continue;
    }
    double number = 0.0;
    const auto [end, status] = std::from_chars(value.data(), value.data() + value.size(), number);
    if (status == std::errc() && end == value.data() + value.size() && std::isfinite(number)) {
      gait[key] = number;
    } else {
      gait[key] = value;
    }
  }
  request["gait"] = std::move(gait);
  return request.dump();
}

Page gait_report_page(std::string_view reply) {
  const nlohmann::json answer = nlohmann::json::parse(reply);
  if (answer.at("ok").get<bool>()) return {200, "text/html; charset=utf-8", answer.at("result").at("html").get<std::string>()};
  const nlohmann::json& error = answer.at("error");
  std::string body = error.at("code").get<std::string>() + ": " + error.at("message").get<std::string>();
  if (const auto field = error.find("field"); field != error.end()) body += " (at " + field->get<std::string>() + ")";
  const std::string code = error.at("code").get<std::string>();
  return {code == "not_found" ? 404u : code == "bad_request" ? 400u : 500u, "text/plain; charset=utf-8", body + "\n"};
}

}  // namespace strider::server
