#pragma once
// The humanoids a service knows, by name, each with the motion-capture clip it came with, if any.
// Safe to use from any number of threads at once.

#include <array>
#include <cstddef>
#include <memory>
#include <shared_mutex>
#include <string>
#include <string_view>
#include <vector>

#include "strider/motion/limb_ik.h"
#include "strider/motion/skeleton.h"

namespace strider::motion {
class Clip;  // clip.h
}

namespace strider::protocol {

enum class LoadOutcome { loaded, name_taken, full };

class HumanoidRegistry {
 public:
  struct Entry {
    std::string name;
    motion::SharedSkeleton skeleton;
    std::shared_ptr<const motion::Clip> clip;  // null for a humanoid without one
    // Its arms and legs by motion::Limb, built once as it is loaded: null where it has none.
    std::array<std::shared_ptr<const motion::LimbChain>, 4> limbs;
  };

  // Starts with the built-in Little humanoid, named "Little"; holds at most `capacity` humanoids
  // (Little among them) at once.
  explicit HumanoidRegistry(std::size_t capacity);

  LoadOutcome load(std::string name, motion::SharedSkeleton skeleton, std::shared_ptr<const motion::Clip> clip = nullptr);
  // False when no humanoid has the name. Whoever still holds the skeleton keeps using it.
  bool unload(std::string_view name);
  // Nothing (a null pointer) when no humanoid has the name.
  motion::SharedSkeleton find(std::string_view name) const;
  // The limb chain of the humanoid of that name; nothing when no humanoid has the name or it has
  // no such limb.
  std::shared_ptr<const motion::LimbChain> find_limb(std::string_view name, motion::Limb limb) const;
  // Nothing when no humanoid has the name or it has no clip.
  std::shared_ptr<const motion::Clip> find_clip(std::string_view name) const;
  // In the order they were loaded.
  std::vector<Entry> list() const;

 private:
  mutable std::shared_mutex mutex_;
  std::size_t capacity_;
  std::vector<Entry> entries_;
};

}  // namespace strider::protocol
