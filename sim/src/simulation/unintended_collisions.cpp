#include "veritas/sim/unintended_collisions.hpp"

#include <algorithm>

namespace veritas::sim {

void UnintendedCollisions::observe(double time_s_now, double dt_s, std::span<const Touch> now) {
  std::vector<std::size_t> touching;
  for (const Touch& t : now) {
    auto it = std::find_if(contacts.begin(), contacts.end(), [&](const UnintendedContact& c) { return c.bone == t.bone && c.object == t.object; });
    if (it == contacts.end()) {
      contacts.push_back({std::string(t.bone), std::string(t.object), 0, time_s_now, 0.0, 0.0});
      it = contacts.end() - 1;
    }
    const std::size_t i = static_cast<std::size_t>(it - contacts.begin());
    if (std::find(touching.begin(), touching.end(), i) != touching.end()) continue;  // one pair, several geoms
    touching.push_back(i);
    if (std::find(touching_.begin(), touching_.end(), i) == touching_.end()) ++it->count;
    it->time_s += dt_s;
    it->max_depth_m = std::max(it->max_depth_m, t.depth_m);
    max_depth_m = std::max(max_depth_m, t.depth_m);
  }
  if (!touching.empty()) time_s += dt_s;
  std::vector<std::string> objects;
  for (std::size_t i : touching)
    if (std::find(objects.begin(), objects.end(), contacts[i].object) == objects.end()) objects.push_back(contacts[i].object);
  for (const std::string& o : objects)
    if (std::find(touching_objects_.begin(), touching_objects_.end(), o) == touching_objects_.end()) ++count;
  touching_ = std::move(touching);
  touching_objects_ = std::move(objects);
}

}  // namespace veritas::sim
