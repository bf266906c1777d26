#include "veritas/sim/hand_configuration.hpp"

#include "veritas/sim/math.hpp"

namespace veritas::sim {
namespace {

/// The four fingers' flexion at MCP (A), PIP (B) and DIP (C), closing.
void flex_fingers(HandConfiguration& c, std::initializer_list<const char*> fingers, double a_deg, double b_deg, double c_deg) {
  for (const char* f : fingers) {
    c.dofs.push_back({f, 'A', "flexion", deg_to_rad(a_deg), true});
    c.dofs.push_back({f, 'B', "flexion", deg_to_rad(b_deg), true});
    c.dofs.push_back({f, 'C', "flexion", deg_to_rad(c_deg), true});
  }
}

}  // namespace

std::string_view grasp_type_name(GraspType type) {
  switch (type) {
    case GraspType::Power: return "power";
    case GraspType::Pinch: return "pinch";
    case GraspType::Hook: return "hook";
  }
  return "power";
}

std::vector<HandConfiguration> default_hand_configurations() {
  std::vector<HandConfiguration> out;
  // Power (cylindrical wrap): the handle lies across the fingers' bases, beyond the distal palm; the
  // four fingers close fully around it; the thumb, turned towards the fingers first, swings out of
  // the palm's plane (palmar abduction) onto it.
  HandConfiguration power{"power", GraspType::Power, {}, {"Thumb", "Index", "Middle", "Ring", "Pinky"}, 0.6, false};
  flex_fingers(power, {"Index", "Middle", "Ring", "Pinky"}, 90, 100, 80);
  power.dofs.push_back({"Thumb", 'A', "flexion", deg_to_rad(15), false});
  power.dofs.push_back({"Thumb", 'A', "abduction", deg_to_rad(60), true});
  power.dofs.push_back({"Thumb", 'B', "flexion", deg_to_rad(50), true});
  power.dofs.push_back({"Thumb", 'C', "flexion", deg_to_rad(70), true});
  out.push_back(power);

  // Pinch (thumb pad to index pad): the thumb swings out of the palm's plane (palmar abduction) to
  // meet the flexed index; the other fingers curl out of the way.
  HandConfiguration pinch{"pinch", GraspType::Pinch, {}, {"Thumb", "Index"}, 0.0, true};
  pinch.dofs.push_back({"Thumb", 'A', "abduction", deg_to_rad(40), true});
  pinch.dofs.push_back({"Thumb", 'B', "flexion", deg_to_rad(10), true});
  pinch.dofs.push_back({"Thumb", 'C', "flexion", deg_to_rad(10), true});
  pinch.dofs.push_back({"Index", 'A', "flexion", deg_to_rad(50), true});
  pinch.dofs.push_back({"Index", 'B', "flexion", deg_to_rad(50), true});
  pinch.dofs.push_back({"Index", 'C', "flexion", deg_to_rad(30), true});
  flex_fingers(pinch, {"Middle", "Ring", "Pinky"}, 70, 90, 60);
  out.push_back(pinch);

  // Hook: the handle hangs in the flexed fingers beyond the palm, the thumb stays extended (out).
  HandConfiguration hook{"hook", GraspType::Hook, {}, {"Index", "Middle", "Ring", "Pinky"}, 0.85, false};
  flex_fingers(hook, {"Index", "Middle", "Ring", "Pinky"}, 20, 100, 80);
  hook.dofs.push_back({"Thumb", 'A', "flexion", deg_to_rad(-20), false});
  out.push_back(hook);
  return out;
}

}  // namespace veritas::sim
