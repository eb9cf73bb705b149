#include "strider/protocol/humanoid_registry.h"

#include <algorithm>
#include <mutex>
#include <utility>

#include "strider/motion/default_humanoid.h"

namespace strider::protocol {
namespace {

HumanoidRegistry::Entry entry_of(std::string name, motion::SharedSkeleton skeleton, std::shared_ptr<const motion::Clip> clip) {
  HumanoidRegistry::Entry entry{std::move(name), std::move(skeleton), std::move(clip), {}};
  for (const motion::Limb limb : {motion::Limb::left_arm, motion::Limb::right_arm, motion::Limb::left_leg, motion::Limb::right_leg}) {
    auto chain = motion::LimbChain::build(entry.skeleton, limb);
    if (chain) entry.limbs[static_cast<std::size_t>(limb)] = std::make_shared<const motion::LimbChain>(std::move(chain).value());
  }
  return entry;
}

}  // namespace

HumanoidRegistry::HumanoidRegistry(std::size_t capacity) : capacity_(capacity) {
  entries_.push_back(entry_of("Little", motion::little_humanoid(), nullptr));
}

LoadOutcome HumanoidRegistry::load(std::string name, motion::SharedSkeleton skeleton,
                                   std::shared_ptr<const motion::Clip> clip) {
  Entry entry = entry_of(std::move(name), std::move(skeleton), std::move(clip));  // outside the lock
  const std::unique_lock lock(mutex_);
  const auto named = [&entry](const Entry& held) { return held.name == entry.name; };
  if (std::any_of(entries_.begin(), entries_.end(), named)) return LoadOutcome::name_taken;
  if (entries_.size() >= capacity_) return LoadOutcome::full;
  entries_.push_back(std::move(entry));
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

std::shared_ptr<const motion::LimbChain> HumanoidRegistry::find_limb(std::string_view name, motion::Limb limb) const {
  const std::shared_lock lock(mutex_);
  const auto entry = std::find_if(entries_.begin(), entries_.end(), [name](const Entry& e) { return e.name == name; });
  return entry == entries_.end() ? nullptr : entry->limbs[static_cast<std::size_t>(limb)];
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
