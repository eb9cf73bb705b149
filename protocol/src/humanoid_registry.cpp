#include "strider/protocol/humanoid_registry.h"

#include <algorithm>
#include <mutex>
#include <utility>

#include "strider/motion/default_humanoid.h"

namespace strider::protocol {

HumanoidRegistry::HumanoidRegistry(std::size_t capacity) : capacity_(capacity) {
  entries_.push_back({"Little", motion::little_humanoid(), nullptr});
}

LoadOutcome HumanoidRegistry::load(std::string name, motion::SharedSkeleton skeleton,
                                   std::shared_ptr<const motion::Clip> clip) {
  const std::unique_lock lock(mutex_);
  const auto named = [&name](const Entry& entry) { return entry.name == name; };
  if (std::any_of(entries_.begin(), entries_.end(), named)) return LoadOutcome::name_taken;
  if (entries_.size() >= capacity_) return LoadOutcome::full;
  entries_.push_back({std::move(name), std::move(skeleton), std::move(clip)});
  return LoadOutcome::loaded;
}

bool HumanoidRegistry::unload(std::string_view name) {
  const std::unique_lock lock(mutex_);
  return std::erase_if(entries_, [name](const Entry& entry) { return entry.name == name; }) > 0;
}

motion::SharedSkeleton HumanoidRegistry::find(std::string_view name) const {
  const std::shared_lock lock(mutex_);
  const auto entry = std::find_if(entries_.begin(), entries_.end(), [name](const Entry& e) { return e.name == name; });
  return entry == entries_.end() ? nullptr : entry->skeleton;
}

std::shared_ptr<const motion::Clip> HumanoidRegistry::find_clip(std::string_view name) const {
  const std::shared_lock lock(mutex_);
  const auto entry = std::find_if(entries_.begin(), entries_.end(), [name](const Entry& e) { return e.name == name; });
  return entry == entries_.end() ? nullptr : entry->clip;
}

std::vector<HumanoidRegistry::Entry> HumanoidRegistry::list() const {
  const std::shared_lock lock(mutex_);
  return entries_;
}

}  // namespace strider::protocol
