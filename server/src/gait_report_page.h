#pragma once
// GET /gait-report: the gait report page (proto/PROTOCOL.md, gait.report) for a walk whose humanoid
// and gait come in the query string, for people with a browser: the viewer links to it.

#include <string>
#include <string_view>

namespace strider::server {

// The gait.report request (JSON text, "html": true) of a query string such as
// "humanoid=Little&velocity=6&stance_knee_flexion=0.3": `humanoid` names the humanoid (default
// `default_humanoid`), every other key a gait field; values are percent-decoded and go as JSON
// numbers when they read as finite numbers, as strings otherwise (the protocol then refuses them).
std::string gait_report_request(std::string_view query, std::string_view default_humanoid);

// The page of a gait.report reply, or, for an error reply, its message: the HTTP status, content
// type and body to send.
struct Page {
  unsigned status = 200;
  std::string content_type;
  std::string body;
};
Page gait_report_page(std::string_view reply);

}  // namespace strider::server
