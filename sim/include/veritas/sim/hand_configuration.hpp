#pragma once
// Predefined hand configurations of the grasp planner (seed §3.3.3): the finger joint angles each
// grasp closes towards, and where the object sits in the hand. Side-independent: a DoF is named by
// finger, phalanx and DoF name ("Index", 'B', "flexion"), the skeleton's joint being
// <Side><Finger><Phalanx>_joint (the left hand's axes are mirrored, so the same angles grasp alike).
#include <string>
#include <string_view>
#include <vector>

namespace veritas::sim {

/// Power: a cylindrical wrap, every finger and the thumb around a handle against the palm.
/// Pinch: thumb pad against the index pad. Hook: the four fingers flexed, the thumb out, the palm off
/// the object (a bag's handle, a drawer's lip).
enum class GraspType { Power, Pinch, Hook };
std::string_view grasp_type_name(GraspType type);  ///< "power", "pinch", "hook"

struct FingerDofTarget {
  std::string finger;  ///< "Thumb", "Index", "Middle", "Ring", "Pinky"
  char phalanx = 'A';  ///< 'A' (proximal) to 'C' (distal)
  std::string dof;     ///< the skeleton's DoF name ("flexion", "abduction")
  double angle_rad = 0.0;
  /// true: closed from 0 towards angle_rad until the phalanx touches the object; false: a pre-shape
  /// set before closing (the thumb's palmar abduction, a finger's spread).
  bool closes = true;
};

struct HandConfiguration {
  std::string name;
  GraspType type = GraspType::Power;
  std::vector<FingerDofTarget> dofs;  ///< finger DoFs not listed stay at 0 (straight)
  /// Fingers whose contacts the score counts (the others only keep out of the way).
  std::vector<std::string> grasping_fingers;
  /// Where the object's centre goes, in the palm PoI's frame: this far from the palm centre towards
  /// the fingers, in hand lengths (wrist to the middle finger's base), and the object's half
  /// thickness plus the standoff off the palm surface. Unused when object_at_fingertips.
  double offset_towards_fingers_hand_lengths = 0.0;
  /// Pinch: the object's centre goes where the grasping fingers' tips meet in the closed configuration.
  bool object_at_fingertips = false;
};

/// Power, pinch and hook, with joint angles within the skeleton's ranges of motion (build_skeleton:
/// MCP flexion 90°, PIP 100°, DIP 90°; thumb CMC flexion 15°, palmar abduction 70°, MCP 50°, IP 80°).
std::vector<HandConfiguration> default_hand_configurations();

}  // namespace veritas::sim
