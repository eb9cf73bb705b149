// Proves that the hot paths allocate nothing: this program counts every operator new.
#include <atomic>
#include <cstdlib>
#include <new>

#include <catch2/catch.hpp>

#include "strider/motion/default_humanoid.h"
#include "strider/motion/pose.h"

namespace {
std::atomic<long> allocations{0};
}

void* operator new(std::size_t size) {
  ++allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace strider::motion;

TEST_CASE("forward kinematics allocates nothing") {
  const Skeleton& little = *little_humanoid();
  Pose pose(little);
  pose.local_rotations[3] = rotation_from_euler({0.5, 0.1, -0.2});
  WorldPose world(little);
  const long before = allocations.load();
  for (int i = 0; i < 1000; ++i) forward_kinematics(little, pose, world);
  CHECK(allocations.load() == before);
}

TEST_CASE("Euler conversion and limit checks allocate nothing") {
  const Skeleton& little = *little_humanoid();
  const long before = allocations.load();
  bool all = true;
  for (int i = 0; i < 1000; ++i) {
    const glm::dquat q = rotation_from_euler({0.001 * i, 0.2, -0.1});
    all = within_limits(little.limits()[3], q) && all;
    (void)euler_from_rotation(q);
  }
  CHECK(allocations.load() == before);
  CHECK(all);
}

TEST_CASE("the allocation counter sees allocations") {
  const long before = allocations.load();
  void* p = ::operator new(16);  // a call, not a new-expression, so it cannot be elided
  ::operator delete(p);
  CHECK(allocations.load() == before + 1);
}
