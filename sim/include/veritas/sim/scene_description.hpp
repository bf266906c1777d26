#pragma once
// The immutable model of a scene (seed §4.1-4.5; CONTRACT §5 "Scene"): objects with their shapes,
// poses and points of interest, PoI sets, DoF-chains with their configurations, and scene rules.
// Plain data: the JSON layer (api/) fills it, validate_scene() checks it, Scene runs it.
// Units inside the simulator: metres, kilograms, seconds, radians (documents use degrees).
#include "veritas/sim/math.hpp"

#include <array>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace veritas::sim {

// ---- Objects (§4.1) ------------------------------------------------------------------------

/// Static: geometry only, no mass (forces on it are negated). Floor: a static usable as floor
/// (CollisionGroup::Floor). Moveable: an ODE body with mass and the inertia of its shape.
enum class ObjectKind { Static, Moveable, Floor };

struct BoxShape { Vec3 size_m = Vec3::Ones(); };          ///< full edge lengths along local x, y, z
struct SphereShape { double radius_m = 0.1; };
/// Along local z; length_m is end to end, both caps included (as Shape in the skeleton), so
/// length_m >= 2 radius_m (equal: a sphere).
struct CapsuleShape { double radius_m = 0.05; double length_m = 0.2; };
struct CylinderShape { double radius_m = 0.05; double length_m = 0.1; };  ///< along local z
/// A triangle mesh read by assimp (any format it reads), scaled per axis in the object frame.
/// A moveable mesh gets the inertia of its bounding box, centred on the object origin.
struct MeshShape { std::string asset_path; Vec3 scale = Vec3::Ones(); };

using ObjectShape = std::variant<BoxShape, SphereShape, CapsuleShape, CylinderShape, MeshShape>;

/// Position and orientation in the world (z up). Documents may give euler_deg; the JSON layer
/// turns them into this quaternion. Normalised at build time.
struct ObjectPose {
  Vec3 position_m = Vec3::Zero();
  Quat rotation = Quat::Identity();
};

/// A point of interest (§4.2), in the object frame; it follows every motion of its object.
/// look_at (a point, object frame) and up (a direction, object frame) orient the PoI frame.
struct PoiDescription {
  std::string name;
  Vec3 position_m = Vec3::Zero();
  std::optional<Vec3> look_at_m;
  std::optional<Vec3> up;
};

struct ObjectDescription {
  std::string name;
  ObjectKind kind = ObjectKind::Static;
  ObjectShape shape = BoxShape{};
  ObjectPose pose;
  double mass_kg = 0.0;                       ///< moveables only; must be > 0 for them
  std::array<double, 4> color{0.7, 0.7, 0.7, 1.0};  ///< RGBA in [0, 1], for viewers only
  std::vector<PoiDescription> pois;
};

/// PoIs grouped for ik-chains with several end effectors (§4.2); points are "object/poi".
struct PoiSetDescription {
  std::string name;
  std::vector<std::string> points;
};

// ---- DoF-chains (§4.3, Figures 54-55) -------------------------------------------------------

enum class DofType { Rotational, Translational };

/// "Spring attributes": a desired relative velocity (rad/s or m/s) and the largest torque (N m)
/// or force (N) spent to reach it (an ODE joint motor).
struct DofSpring {
  double velocity = 0.0;
  double max_force = 0.0;
};

/// One DoF element. Axis and anchor are in world coordinates of the scene as built (the
/// anchor matters for rotational DoFs only). The range is relative to the initial relative
/// pose of the two objects (zero = as built): rad for rotational DoFs (within [-pi, pi], ODE's
/// hinge stops), m for translational ones; infinite bounds mean no stop.
struct DofElement {
  DofType type = DofType::Rotational;
  Vec3 axis = Vec3::UnitZ();
  Vec3 anchor_m = Vec3::Zero();
  double range_min = -std::numeric_limits<double>::infinity();
  double range_max = std::numeric_limits<double>::infinity();
  std::optional<DofSpring> spring;
  double resistance = 0.0;  ///< N m or N: friction opposing any relative motion
};

/// Object configurations (§4.4): named DoF value vectors (one value per DoF, rad or m).
using ChainConfigurations = std::map<std::string, std::vector<double>>;

/// A DoF-chain: child (start element, moveable) -- dofs[0] -- ... -- dofs[n-1] -- parent (end
/// element, moveable or static; a static parent is the world). dofs[0] is next to the child, as
/// in Figure 54. Several chains may join one pair; only one of them is active at a time.
struct DofChainDescription {
  std::string name;
  std::string child;
  std::string parent;
  bool active = true;
  std::vector<DofElement> dofs;
  ChainConfigurations configurations;
};

// ---- Scene rules (§4.5, Tables 8 and 9) ------------------------------------------------------

enum class RuleConditionType {
  DofValueBiggerThanParam1,
  DofValueSmallerThanParam1,
  DofValueBiggerOrEqualToParam1,
  DofValueSmallerOrEqualToParam1,
  DofChainIsActive,
  DofChainIsNotActive,
  AlwaysTrue,
};

enum class RuleResultType {
  DofChainActivate,
  DofChainDeactivate,
  MoveableCannotCollideWithMoveable,
  MoveableCannotCollideWithStatic,
  DofSetParam_rangeMin,
  DofSetParam_rangeMax,
  DofSetParam_fResist,
  DofSetParam_velocSpring,
};

/// Table 8. Param. A = chain, Param. B = dof_index, Param. 1 = param1 (rad or m) for the
/// DofValue* conditions; chain only for DofChainIs*; nothing for AlwaysTrue.
struct RuleCondition {
  RuleConditionType type = RuleConditionType::AlwaysTrue;
  std::string chain;
  int dof_index = 0;
  double param1 = 0.0;
};

/// Table 9. DofChain*: chain. MoveableCannotCollideWith*: object_a (moveable) and object_b
/// (moveable, or static/floor). DofSetParam_*: chain, dof_index and the new value param1
/// (rad or m for ranges, N m or N for fResist, rad/s or m/s for velocSpring).
struct RuleResult {
  RuleResultType type = RuleResultType::DofChainActivate;
  std::string chain;
  int dof_index = 0;
  double param1 = 0.0;
  std::string object_a;
  std::string object_b;
};

/// All conditions must hold for the results to be applied (§4.5).
struct SceneRule {
  std::string name;
  std::vector<RuleCondition> conditions;
  std::vector<RuleResult> results;
};

// ---- Scene sounds (seed §3.5; issue 12 item 7) ----------------------------------------------

/// A steady tone in the scene, for audibility checks (veritas/sim/scene_sound.hpp): its level is
/// given at reference_distance_m from the source in the free field. The source is a PoI
/// ("object/poi", it follows its object) or, when `source` is empty, a fixed world position.
/// The ranges validate_scene() accepts: the audible range, and from below the best threshold
/// (about -10 dB SPL at 3-4 kHz, ISO 389-7) to above the threshold of pain (about 130 dB SPL).
inline constexpr double kSoundFrequencyMinHz = 20.0;
inline constexpr double kSoundFrequencyMaxHz = 20000.0;
inline constexpr double kSoundLevelMinDbSpl = -20.0;
inline constexpr double kSoundLevelMaxDbSpl = 140.0;

struct SoundDescription {
  std::string name;
  double frequency_hz = 1000.0;          ///< 20..20000 Hz
  double level_db_spl = 60.0;            ///< -20..140 dB SPL, at reference_distance_m
  double reference_distance_m = 1.0;     ///< > 0
  std::string source;                    ///< "object/poi", or empty with position_m
  std::optional<Vec3> position_m;        ///< world, when there is no source
};

struct SceneDescription {
  /// The gravity the run's PhysicsWorld is created with (the Scene does not change the world's).
  Vec3 gravity_m_s2{0.0, 0.0, -9.81};
  std::vector<ObjectDescription> objects;
  std::vector<PoiSetDescription> poi_sets;
  std::vector<DofChainDescription> dof_chains;
  std::vector<SceneRule> rules;
  std::vector<SoundDescription> sounds;
};

/// Names exactly as in Tables 8/9 and CONTRACT §5 (for the JSON layer and messages).
std::string_view rule_condition_type_name(RuleConditionType type);
std::string_view rule_result_type_name(RuleResultType type);
std::optional<RuleConditionType> rule_condition_type_from_name(std::string_view name);
std::optional<RuleResultType> rule_result_type_from_name(std::string_view name);
std::string_view object_kind_name(ObjectKind kind);  ///< "static", "moveable", "floor"

}  // namespace veritas::sim
