#pragma once
// What a fuzz target does when an input breaks a promise of the code under test: it says which and
// aborts, so that libFuzzer keeps the input as a crash and a replay fails.

#include <cstdio>
#include <cstdlib>
#include <string_view>

namespace strider::fuzz {

[[noreturn]] inline void finding(std::string_view promise, std::string_view detail = "") {
  std::fprintf(stderr, "finding: %.*s\n%.*s\n", static_cast<int>(promise.size()), promise.data(),
               static_cast<int>(detail.size()), detail.data());
  std::abort();
}

}  // namespace strider::fuzz
