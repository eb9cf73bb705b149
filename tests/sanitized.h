#pragma once

// Whether this test build carries sanitizers (STRIDER_SANITIZE, tests/CMakeLists.txt). Sanitized
// programs run 10 to 40 times as slowly: tests that search densely or load the server heavily ask
// less of them there, and the normal build runs them in full.

namespace strider::testing {

#ifdef STRIDER_SANITIZED
inline constexpr bool sanitized = true;
#else
inline constexpr bool sanitized = false;
#endif

}  // namespace strider::testing
