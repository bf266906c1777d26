#include "veritas/api/scenario_document.hpp"

#include "veritas/sim/high_level_actions.hpp"
#include "veritas/sim/ik_chain.hpp"
#include "veritas/sim/skeleton.hpp"
#include "veritas/sim/task_manager.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <set>

namespace veritas::api {

using nlohmann::json;
using C = sim::TaskConditionType;
using R = sim::TaskResultType;

namespace {

template <std::size_t N, class Name>
std::array<std::string_view, N> names_of(Name name) {
  std::array<std::string_view, N> out{};
  for (std::size_t i = 0; i < N; ++i) out[i] = name(i);
  return out;
}
constexpr std::size_t kConditionCount = sim::kTaskConditionTypeCount;
constexpr std::size_t kResultCount = sim::kTaskResultTypeCount;
constexpr std::size_t kActionCount = static_cast<std::size_t>(sim::ActionType::Wait) + 1;
const std::array<std::string_view, kConditionCount> kConditions =
    names_of<kConditionCount>([](std::size_t i) { return sim::task_condition_type_name(static_cast<C>(i)); });
const std::array<std::string_view, kResultCount> kResults =
    names_of<kResultCount>([](std::size_t i) { return sim::task_result_type_name(static_cast<R>(i)); });
const std::array<std::string_view, kActionCount> kActions =
    names_of<kActionCount>([](std::size_t i) { return sim::action_type_name(static_cast<sim::ActionType>(i)); });
const std::array<std::string_view, 4> kStates =
    names_of<4>([](std::size_t i) { return sim::task_state_name(static_cast<sim::TaskState>(i)); });
constexpr std::array<std::string_view, 2> kMethods = {"numerical", "analytical"};  // IkMethod::Numerical, Analytical
constexpr std::array<std::string_view, 2> kArms = {"right", "left"};

/// The seed's skeleton: joint names, DoF counts, bones and PoIs do not depend on the body size.
const sim::Skeleton& skeleton() {
  static const sim::Skeleton s = sim::build_skeleton();
  return s;
}


// ---- the scene's names (when a scene is given) ---------------------------------------------------

const sim::DofChainDescription* find_chain(const sim::SceneDescription* s, const std::string& name) {
  if (s == nullptr) return nullptr;
  for (const sim::DofChainDescription& c : s->dof_chains)
    if (c.name == name) return &c;
  return nullptr;
}
/// True when the scene says the DoF is rotational (its thresholds are degrees in documents).
bool is_rotational(const sim::SceneDescription* s, const std::string& chain, int index) {
  const sim::DofChainDescription* c = find_chain(s, chain);
  return c != nullptr && index >= 0 && static_cast<std::size_t>(index) < c->dofs.size() &&
         c->dofs[static_cast<std::size_t>(index)].type == sim::DofType::Rotational;
}
double dof_to_rad(const sim::SceneDescription* s, const std::string& chain, int index, double v) {
  return is_rotational(s, chain, index) ? sim::deg_to_rad(v) : v;
}
double dof_to_doc(const sim::SceneDescription* s, const std::string& chain, int index, double v) {
  return is_rotational(s, chain, index) ? degrees_for_document(v) : v;
}

// ---- members of each condition, result and action type -------------------------------------------

enum Member : unsigned {
  kRule = 1u << 0,
  kTask = 1u << 1,
  kValue = 1u << 2,
  kIkChain = 1u << 3,
  kPoiSet = 1u << 4,
  kPose = 1u << 5,
  kDofChain = 1u << 6,
  kDofIndex = 1u << 7,
  kState = 1u << 8,
  kMessage = 1u << 9,
  kDuration = 1u << 10,
  kConfiguration = 1u << 11,
  kBone = 1u << 12,
  kObject = 1u << 13,
  kPoi = 1u << 14,
  kPosition = 1u << 15,
  kSound = 1u << 16,
};
// Document order of the keys (messages list the valid keys in this order).
constexpr std::array<std::pair<Member, std::string_view>, 17> kMemberKeys = {{
    {kRule, "rule"}, {kTask, "task"}, {kValue, "value"}, {kIkChain, "ik_chain"}, {kPoiSet, "poi_set"}, {kPose, "pose"},
    {kDofChain, "dof_chain"}, {kDofIndex, "dof_index"}, {kState, "state"}, {kMessage, "message"}, {kDuration, "duration_s"},
    {kConfiguration, "configuration"}, {kBone, "bone"}, {kObject, "object"}, {kPoi, "poi"}, {kPosition, "position"},
    {kSound, "sound"},
}};

enum class Unit { Seconds, Count, Metres, Degrees, Dof, Share };

struct ConditionSpec {
  unsigned members = 0;
  Unit unit = Unit::Seconds;
};

ConditionSpec condition_spec(C t) {
  switch (t) {
    case C::TaskJustStarted:
    case C::TaskNotStarted: return {kTask};
    case C::TimeSinceRuleStarted_GreaterThan: return {kRule | kValue, Unit::Seconds};
    case C::TimeSinceTaskStarted_GreaterThan: return {kTask | kValue, Unit::Seconds};
    case C::TimesRuleHasBeenCalled:
    case C::TimesRuleHasBeenCalled_GreaterThan: return {kRule | kValue, Unit::Count};
    case C::TimesTaskHasBeenCalled_GreaterThan: return {kTask | kValue, Unit::Count};
    case C::DistanceAverage_EndEffectorsFromPoiSet_GreaterThan:
    case C::DistanceAverage_EndEffectorsFromPoiSet_LessThan: return {kIkChain | kPoiSet | kValue, Unit::Metres};
    case C::RuleStateIs: return {kRule | kState};
    case C::DistanceAll_CurrentAnglesToSpecificPose_LessThan:
    case C::DistanceAll_CurrentAnglesToSpecificPose_GreaterThan: return {kPose | kValue, Unit::Degrees};
    case C::DofValue_GreaterThan:
    case C::DofValue_LessThan: return {kDofChain | kDofIndex | kValue, Unit::Dof};
    case C::L0_ComparePoseValid:
    case C::L0_ComparePoseInvalid: return {kPose};
    case C::TargetVisible_GreaterThan: return {kObject | kValue, Unit::Share};
    case C::SoundAudible: return {kSound};
    case C::OnLoadScenario:
    case C::HumanoidIsFree:
    case C::L0_PassAsTrue: break;
  }
  return {};
}
/// Members a condition may leave out: the rule and task default to the condition's own.
constexpr unsigned kConditionOptional = kRule | kTask | kDofIndex;

struct ResultSpec {
  unsigned members = 0;
  unsigned optional = 0;
};

ResultSpec result_spec(R t) {
  switch (t) {
    case R::DisplayMessage: return {kMessage};
    case R::SetTaskState: return {kState | kMessage, kMessage};
    case R::SetRuleState: return {kRule | kState};
    case R::MoveEndEffectorsToPoiSet: return {kIkChain | kPoiSet | kDuration};
    case R::ApplyPoseInstantly: return {kPose};
    // A pose, or (no pose) a planned grasp: the hand (bone) closes on the object at the PoI set.
    case R::ApplyPose: return {kPose | kDuration | kBone | kObject | kPoiSet, kPose | kBone | kObject | kPoiSet};
    case R::FollowPoiSetPath: return {kIkChain | kPoiSet | kDofChain | kConfiguration | kDuration};
    case R::AttachBoneToMoveable: return {kBone | kObject | kPoiSet, kPoiSet};  // held at the PoI set's centre, or the bone's centre of mass
    case R::DeAttachBoneFromMoveable: return {kBone | kObject};
    case R::DeAttachAllMoveables: return {};
    case R::ReportFailure_CannotReach: return {kIkChain | kPoiSet | kMessage, kMessage};
    case R::ReportFailure_CannotPull:
    case R::ReportFailure_CannotPush: return {kDofChain | kConfiguration | kMessage, kMessage};
    case R::LookAt: return {kPoi | kDuration};
    case R::WalkTo: return {kPosition | kDuration};
  }
  return {};
}

std::vector<std::string_view> keys_of(unsigned members) {
  std::vector<std::string_view> keys = {"type"};
  for (const auto& [m, key] : kMemberKeys)
    if (members & m) keys.push_back(key);
  return keys;
}

std::vector<std::string_view> action_keys(sim::ActionType t) {
  using A = sim::ActionType;
  switch (t) {
    case A::Look: return {"type", "poi"};
    case A::Reach: return {"type", "ik_chain", "poi_set", "tolerance_m"};
    case A::Grasp: return {"type", "bone", "object", "ik_chain", "poi_set", "tolerance_m", "pose"};
    case A::Release: return {"type", "bone", "object"};
    case A::Push:
    case A::Pull: return {"type", "ik_chain", "poi_set", "dof_chain", "configuration", "dof", "at_least", "at_most"};
    case A::Walk: return {"type", "to"};
    case A::Pose: return {"type", "pose", "tolerance_deg"};
    case A::Wait: return {"type", "seconds"};
  }
  return {"type"};
}

// ---- JSON -> description ------------------------------------------------------------------------

struct Context {
  ErrorCollector& errors;
  const sim::SceneDescription* scene;
  /// Rule elements and task rules that could not be read: the semantic errors inside are noise.
  std::vector<std::string> broken;
  /// Tasks that could not be read (no rules, or no form): their own "needs rules" error is noise.
  std::vector<std::string> broken_tasks;
  /// Tasks given as actions: their rules are not in the document, errors point at the action.
  std::vector<std::string> actions;
};

/// [x, y] or [x, y, z] in metres.
bool read_position(const json& v, const std::string& p, ErrorCollector& errors, std::vector<double>& out) {
  if (!v.is_array() || (v.size() != 2 && v.size() != 3)) {
    errors.add(p, "must be [x, y] or [x, y, z] (m, world frame)");
    return false;
  }
  std::vector<double> x(v.size(), 0.0);
  bool ok = true;
  for (std::size_t i = 0; i < v.size(); ++i) ok = read_number(v[i], pointer_append(p, i), errors, x[i]) && ok;
  if (ok) out = std::move(x);
  return ok;
}

/// Reads "type" among `types`; false (reported) when absent or unknown.
bool read_type(const json& v, const std::string& p, ErrorCollector& errors, std::span<const std::string_view> types,
               std::string_view what, std::size_t& out) {
  if (!v.is_object()) {
    errors.add(p, "must be an object {\"type\", ...} (" + std::string(what) + "s: " + join_names(types) + ")");
    return false;
  }
  const auto t = v.find("type");
  if (t == v.end()) {
    errors.add(pointer_append(p, "type"), "is required (valid: " + join_names(types) + ")");
    return false;
  }
  return read_choice(*t, pointer_append(p, "type"), errors, types, what, out);
}

void read_state(const ObjectReader& r, sim::TaskState& out) {
  std::size_t s = 0;
  if (r.choice("state", kStates, "state", s, true)) out = static_cast<sim::TaskState>(s);
}

void read_dof_index(const ObjectReader& r, std::string_view key, int& out) {
  std::int64_t index = 0;
  if (r.integer(key, index, 0, 1000)) out = static_cast<int>(index);
}

sim::TaskCondition parse_condition(const json& v, const std::string& p, Context& ctx) {
  sim::TaskCondition c;
  std::size_t type = 0;
  if (!read_type(v, p, ctx.errors, kConditions, "condition type", type)) {
    ctx.broken.push_back(p);
    return c;
  }
  c.type = static_cast<C>(type);
  const ConditionSpec spec = condition_spec(c.type);
  const std::vector<std::string_view> keys = keys_of(spec.members);
  const ObjectReader r(v, p, ctx.errors, keys);
  const auto required = [&](Member m) { return (spec.members & m) && !(kConditionOptional & m); };
  if (spec.members & kRule) r.string("rule", c.rule);
  if (spec.members & kTask) r.string("task", c.task);
  if (spec.members & kIkChain) r.string("ik_chain", c.ik_chain, required(kIkChain));
  if (spec.members & kPoiSet) r.string("poi_set", c.poi_set, required(kPoiSet));
  if (spec.members & kPose) r.string("pose", c.pose, required(kPose));
  if (spec.members & kDofChain) r.string("dof_chain", c.dof_chain, required(kDofChain));
  if (spec.members & kDofIndex) read_dof_index(r, "dof_index", c.dof_index);
  if (spec.members & kState) read_state(r, c.state);
  if (spec.members & kObject) r.string("object", c.object, required(kObject));
  if (spec.members & kSound) r.string("sound", c.sound, required(kSound));
  if (spec.members & kValue) {
    switch (spec.unit) {
      case Unit::Seconds: r.number("value", c.value, {.min = 0.0, .unit = "s"}, true); break;
      case Unit::Count: {
        std::int64_t n = 0;
        if (r.integer("value", n, 0, 1000000000, true)) c.value = static_cast<double>(n);
        break;
      }
      case Unit::Metres: r.number("value", c.value, {.min = 0.0, .unit = "m"}, true); break;
      case Unit::Degrees:
        if (r.number("value", c.value, {.min = 0.0, .unit = "deg (the largest joint angle difference)"}, true)) c.value = sim::deg_to_rad(c.value);
        break;
      case Unit::Share: r.number("value", c.value, {.min = 0.0, .max = 1.0, .max_exclusive = true, .unit = "(a share of the target's pixels)"}, true); break;
      case Unit::Dof:
        if (r.number("value", c.value, {.unit = "deg for a rotational DoF, m for a translational one"}, true))
          c.value = dof_to_rad(ctx.scene, c.dof_chain, c.dof_index, c.value);
        break;
    }
  }
  return c;
}

sim::TaskResult parse_result(const json& v, const std::string& p, Context& ctx) {
  sim::TaskResult x;
  std::size_t type = 0;
  if (!read_type(v, p, ctx.errors, kResults, "result type", type)) {
    ctx.broken.push_back(p);
    return x;
  }
  x.type = static_cast<R>(type);
  const ResultSpec spec = result_spec(x.type);
  const std::vector<std::string_view> keys = keys_of(spec.members);
  const ObjectReader r(v, p, ctx.errors, keys);
  const auto has = [&](Member m) { return (spec.members & m) != 0; };
  const bool req = true;
  if (has(kMessage)) r.string("message", x.message, !(spec.optional & kMessage));
  if (has(kState)) read_state(r, x.state);
  if (has(kRule)) r.string("rule", x.rule, req);
  if (has(kIkChain)) r.string("ik_chain", x.ik_chain, req);
  if (has(kPoiSet)) r.string("poi_set", x.poi_set, !(spec.optional & kPoiSet));
  if (has(kDuration)) r.number("duration_s", x.duration_s, {.min = 0.0, .unit = "s"}, req);
  if (has(kPose)) r.string("pose", x.pose, !(spec.optional & kPose));
  if (has(kDofChain)) r.string("dof_chain", x.dof_chain, req);
  if (has(kConfiguration)) r.string("configuration", x.configuration, req);
  if (has(kBone)) r.string("bone", x.bone, !(spec.optional & kBone));
  if (has(kObject)) r.string("object", x.object, !(spec.optional & kObject));
  if (has(kPoi)) r.string("poi", x.poi, req);
  if (has(kPosition))
    if (const json* pos = r.require("position")) read_position(*pos, r.pointer("position"), ctx.errors, x.position_m);
  return x;
}

sim::TaskRule parse_rule(const json& v, const std::string& p, Context& ctx) {
  sim::TaskRule rule;
  const ObjectReader r(v, p, ctx.errors, {"name", "conditions", "results"});
  if (!r.is_object()) return rule;
  r.string("name", rule.name, true);
  for_each_item(r, "conditions", true, [&](const json& item, const std::string& ip) { rule.conditions.push_back(parse_condition(item, ip, ctx)); });
  for_each_item(r, "results", true, [&](const json& item, const std::string& ip) { rule.results.push_back(parse_result(item, ip, ctx)); });
  return rule;
}

/// The action's members; false when the type could not be read.
bool parse_action(const json& v, const std::string& p, Context& ctx, sim::HighLevelAction& a) {
  std::size_t type = 0;
  if (!read_type(v, p, ctx.errors, kActions, "action type", type)) return false;
  a.type = static_cast<sim::ActionType>(type);
  const std::vector<std::string_view> keys = action_keys(a.type);
  const ObjectReader r(v, p, ctx.errors, keys);
  const auto takes = [&](std::string_view key) { return std::find(keys.begin(), keys.end(), key) != keys.end(); };
  // Missing names are reported by sim::action_errors, with what the action needs them for.
  if (takes("poi")) r.string("poi", a.poi);
  if (takes("ik_chain")) r.string("ik_chain", a.ik_chain);
  if (takes("poi_set")) r.string("poi_set", a.poi_set);
  if (takes("bone")) r.string("bone", a.bone);
  if (takes("object")) r.string("object", a.object);
  if (takes("dof_chain")) r.string("dof_chain", a.dof_chain);
  if (takes("configuration")) r.string("configuration", a.configuration);
  if (takes("pose")) r.string("pose", a.pose);
  if (takes("dof")) read_dof_index(r, "dof", a.dof_index);
  double x = 0.0;
  const NumberRange dof_unit{.unit = "deg for a rotational DoF, m for a translational one"};
  if (takes("at_least") && r.number("at_least", x, dof_unit)) a.at_least = dof_to_rad(ctx.scene, a.dof_chain, a.dof_index, x);
  if (takes("at_most") && r.number("at_most", x, dof_unit)) a.at_most = dof_to_rad(ctx.scene, a.dof_chain, a.dof_index, x);
  if (takes("to"))
    if (const json* to = r.find("to")) read_position(*to, r.pointer("to"), ctx.errors, a.position_m);
  if (takes("tolerance_m")) r.number("tolerance_m", a.tolerance_m, {.min = 0.0, .min_exclusive = true, .unit = "m"});
  if (takes("tolerance_deg") && r.number("tolerance_deg", x, {.min = 0.0, .min_exclusive = true, .unit = "deg"})) a.tolerance_rad = sim::deg_to_rad(x);
  if (takes("seconds")) r.number("seconds", a.seconds, {.min = 0.0, .min_exclusive = true, .unit = "s"}, true);
  return true;
}

constexpr int kMaxDepth = 64;

sim::TaskDescription parse_task(const json& v, const std::string& p, Context& ctx, int depth) {
  sim::TaskDescription t;
  if (depth > kMaxDepth) {
    ctx.errors.add(p, "tasks nest at most " + std::to_string(kMaxDepth) + " levels deep");
    ctx.broken.push_back(p);  // nothing of it was read
    return t;
  }
  const ObjectReader r(v, p, ctx.errors, {"name", "children", "action", "rules", "target_time_s"});
  if (!r.is_object()) {
    ctx.broken.push_back(p);
    return t;
  }
  r.string("name", t.name, true);
  double target = 0.0;
  if (r.number("target_time_s", target, {.min = 0.0, .min_exclusive = true, .unit = "s"})) t.target_time_s = target;

  std::vector<std::string> forms;
  for (const char* k : {"children", "action", "rules"})
    if (r.find(k) != nullptr) forms.emplace_back(k);
  if (forms.size() != 1) {
    ctx.errors.add(p, forms.empty() ? "a task needs one of children (a composite task), action (a high-level action) or rules (seed §5.2)"
                                    : "a task has exactly one of children, action or rules, got " + forms[0] + " and " + forms[1]);
    ctx.broken_tasks.push_back(p);
    return t;
  }
  if (forms[0] == "children") {
    for_each_item(r, "children", false, [&](const json& item, const std::string& ip) { t.children.push_back(parse_task(item, ip, ctx, depth + 1)); });
  } else if (forms[0] == "rules") {
    for_each_item(r, "rules", false, [&](const json& item, const std::string& ip) { t.rules.push_back(parse_rule(item, ip, ctx)); });
  } else {
    const std::string ap = r.pointer("action");
    const std::size_t before = ctx.errors.size();
    sim::HighLevelAction action;
    if (parse_action(*r.find("action"), ap, ctx, action)) {
      // The action's own checks, but where the document already has an error.
      for (const sim::ScenarioError& e : sim::action_errors(action, ap)) {
        std::string message = e.what();
        if (message.rfind(e.field() + ": ", 0) == 0) message.erase(0, e.field().size() + 2);
        if (!ctx.errors.overlaps(e.field())) ctx.errors.add(e.field(), std::move(message));
      }
    }
    if (ctx.errors.size() != before) {
      ctx.broken_tasks.push_back(p);
      return t;
    }
    sim::TaskDescription expanded = sim::expand_action(t.name, action, t.target_time_s, ap);
    t.rules = std::move(expanded.rules);
    t.target_time_s = expanded.target_time_s;
    ctx.actions.push_back(p);
  }
  return t;
}

sim::IkChainSpec parse_ik_chain(const json& v, const std::string& p, Context& ctx) {
  sim::IkChainSpec spec;
  const std::size_t before = ctx.errors.size();
  const ObjectReader r(v, p, ctx.errors, {"name", "root_joint", "effectors", "method"});
  if (!r.is_object()) return spec;
  if (r.string("name", spec.name, true) && spec.name.empty()) ctx.errors.add(r.pointer("name"), "an ik-chain needs a name");
  r.string("root_joint", spec.root_joint, true);
  for_each_item(r, "effectors", true, [&](const json& item, const std::string& ip) {
    sim::IkEffectorSpec e;
    const ObjectReader er(item, ip, ctx.errors, {"name", "poi"});
    er.string("name", e.name);
    er.string("poi", e.poi, true);
    if (e.name.empty()) e.name = e.poi;  // §5.2.1: effectors and PoIs are matched by name
    spec.effectors.push_back(std::move(e));
  });
  std::size_t method = 0;
  if (r.choice("method", kMethods, "ik method", method)) spec.method = method == 0 ? sim::IkMethod::Numerical : sim::IkMethod::Analytical;
  if (ctx.errors.size() == before) {
    try {
      (void)sim::compile_ik_chain(skeleton(), spec);
    } catch (const sim::IkChainError& e) {
      ctx.errors.add(p + e.field(), e.what());
    }
  }
  return spec;
}

/// The ik-chain names the avatar offers: the scenario's and the default ones.
std::set<std::string> chain_names(const sim::ScenarioDescription& s) {
  std::set<std::string> names;
  for (const sim::IkChainSpec& c : sim::default_ik_chains()) names.insert(c.name);
  for (const sim::IkChainSpec& c : s.ik_chains) names.insert(c.name);
  return names;
}

std::string list(const std::set<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out.empty() ? std::string("none") : out;
}

/// The names that need the avatar (ik-chains, bones) and, with a scene, the scene's.
struct NameChecker {
  const sim::SceneDescription* scene;
  std::set<std::string> chains;
  std::vector<FieldError> errors;

  void ik_chain(const std::string& name, const std::string& p) {
    if (!name.empty() && !chains.count(name))
      errors.push_back({p, "unknown ik-chain \"" + name + "\" (the scenario's and the default ones: " + list(chains) + ")"});
  }
  void bone(const std::string& name, const std::string& p) {
    if (!name.empty() && skeleton().find_bone(name) < 0)
      errors.push_back({p, "unknown bone \"" + name + "\": not a bone of the seed's skeleton (e.g. RightHand, LeftHand; see the skeleton document)"});
  }
  void poi_set(const std::string& name, const std::string& p) {
    if (scene == nullptr || name.empty()) return;
    std::set<std::string> names;
    for (const sim::PoiSetDescription& s : scene->poi_sets) names.insert(s.name);
    if (!names.count(name)) errors.push_back({p, "unknown PoI set \"" + name + "\" (the scene's: " + list(names) + ")"});
  }
  /// The chain when it is known (reported otherwise).
  const sim::DofChainDescription* dof_chain(const std::string& name, const std::string& p) {
    if (scene == nullptr || name.empty()) return nullptr;
    if (const sim::DofChainDescription* c = find_chain(scene, name)) return c;
    std::set<std::string> names;
    for (const sim::DofChainDescription& c : scene->dof_chains) names.insert(c.name);
    errors.push_back({p, "unknown DoF-chain \"" + name + "\" (the scene's: " + list(names) + ")"});
    return nullptr;
  }
  void dof_index(const sim::DofChainDescription* c, int index, const std::string& p) {
    if (c != nullptr && index >= 0 && static_cast<std::size_t>(index) >= c->dofs.size())
      errors.push_back({p, "DoF-chain \"" + c->name + "\" has " + std::to_string(c->dofs.size()) + " DoF (indices 0.." +
                               std::to_string(static_cast<int>(c->dofs.size()) - 1) + ")"});
  }
  void configuration(const sim::DofChainDescription* c, const std::string& name, const std::string& p) {
    if (c == nullptr || name.empty() || c->configurations.count(name)) return;
    std::set<std::string> names;
    for (const auto& [n, _] : c->configurations) names.insert(n);
    errors.push_back({p, "unknown configuration \"" + name + "\" of DoF-chain \"" + c->name + "\" (its configurations: " + list(names) + ")"});
  }
  void moveable(const std::string& name, const std::string& p) {
    if (scene == nullptr || name.empty()) return;
    std::set<std::string> names;
    for (const sim::ObjectDescription& o : scene->objects)
      if (o.kind == sim::ObjectKind::Moveable) names.insert(o.name);
    if (!names.count(name)) errors.push_back({p, "unknown moveable object \"" + name + "\" (the scene's moveables: " + list(names) + ")"});
  }
  void poi(const std::string& name, const std::string& p) {
    if (scene == nullptr || name.empty()) return;
    const std::size_t slash = name.find('/');
    if (slash == std::string::npos) {
      errors.push_back({p, "must name a PoI as \"object/poi\", got \"" + name + "\""});
      return;
    }
    const std::string object = name.substr(0, slash), point = name.substr(slash + 1);
    for (const sim::ObjectDescription& o : scene->objects)
      if (o.name == object) {
        for (const sim::PoiDescription& q : o.pois)
          if (q.name == point) return;
        errors.push_back({p, "object \"" + object + "\" has no PoI \"" + point + "\""});
        return;
      }
    errors.push_back({p, "unknown object \"" + object + "\" in \"" + name + "\""});
  }

  void task(const sim::TaskDescription& t, const std::string& p) {
    for (std::size_t i = 0; i < t.children.size(); ++i) task(t.children[i], p + "/children/" + std::to_string(i));
    for (std::size_t i = 0; i < t.rules.size(); ++i) {
      const sim::TaskRule& rule = t.rules[i];
      const std::string rp = p + "/rules/" + std::to_string(i);
      for (std::size_t k = 0; k < rule.conditions.size(); ++k) {
        const sim::TaskCondition& c = rule.conditions[k];
        const std::string cp = rp + "/conditions/" + std::to_string(k);
        const unsigned m = condition_spec(c.type).members;
        if (m & kIkChain) ik_chain(c.ik_chain, cp + "/ik_chain");
        if (m & kPoiSet) poi_set(c.poi_set, cp + "/poi_set");
        if (m & kDofChain) dof_index(dof_chain(c.dof_chain, cp + "/dof_chain"), c.dof_index, cp + "/dof_index");
      }
      for (std::size_t k = 0; k < rule.results.size(); ++k) {
        const sim::TaskResult& x = rule.results[k];
        const std::string xp = rp + "/results/" + std::to_string(k);
        const unsigned m = result_spec(x.type).members;
        if (m & kIkChain) ik_chain(x.ik_chain, xp + "/ik_chain");
        if ((m & kPoiSet) && !x.poi_set.empty()) poi_set(x.poi_set, xp + "/poi_set");
        if (m & kDofChain) configuration(dof_chain(x.dof_chain, xp + "/dof_chain"), x.configuration, xp + "/configuration");
        if (m & kBone) bone(x.bone, xp + "/bone");
        if (m & kObject) moveable(x.object, xp + "/object");
        if (m & kPoi) poi(x.poi, xp + "/poi");
      }
    }
  }
};

bool within(std::string_view a, std::string_view b) {
  return a.size() >= b.size() && a.substr(0, b.size()) == b && (a.size() == b.size() || a[b.size()] == '/');
}

/// Whether a semantic error at `pointer` may be caused by an error the document already has: one
/// at the same place, inside it or around it. The missing success / failure rule of a task (at
/// ".../rules") is caused only by a result that could not be read (a SetTaskState, maybe).
bool hidden_by(const ErrorCollector& found, const std::string& pointer) {
  const std::string_view tail = "/rules";
  if (pointer.size() < tail.size() || pointer.compare(pointer.size() - tail.size(), tail.size(), tail) != 0) return found.overlaps(pointer);
  for (const FieldError& e : found.errors()) {
    if (within(pointer, e.pointer)) return true;
    if (within(e.pointer, pointer) && e.pointer.find("/results", pointer.size()) != std::string::npos) return true;
  }
  return false;
}

/// An error inside an expanded action's rules, moved to the action member the client wrote.
std::string at_action(const std::string& pointer, const std::vector<std::string>& actions) {
  for (const std::string& a : actions) {
    if (!within(pointer, a + "/rules")) continue;
    const std::string key = pointer.substr(pointer.rfind('/') + 1);
    if (key == "duration_s") return a + "/target_time_s";
    if (key == "dof_index") return a + "/action/dof";
    if (key == "position") return a + "/action/to";
    for (const char* k : {"ik_chain", "poi_set", "dof_chain", "configuration", "bone", "object", "poi", "pose"})
      if (key == k) return a + "/action/" + key;
    return a + "/action";
  }
  return pointer;
}

// ---- description -> JSON ------------------------------------------------------------------------

json condition_json(const sim::TaskCondition& c, const sim::SceneDescription* scene) {
  json j{{"type", sim::task_condition_type_name(c.type)}};
  const ConditionSpec spec = condition_spec(c.type);
  if ((spec.members & kRule) && !c.rule.empty()) j["rule"] = c.rule;
  if ((spec.members & kTask) && !c.task.empty()) j["task"] = c.task;
  if (spec.members & kIkChain) j["ik_chain"] = c.ik_chain;
  if (spec.members & kPoiSet) j["poi_set"] = c.poi_set;
  if (spec.members & kPose) j["pose"] = c.pose;
  if (spec.members & kDofChain) j["dof_chain"] = c.dof_chain;
  if (spec.members & kDofIndex) j["dof_index"] = c.dof_index;
  if (spec.members & kState) j["state"] = sim::task_state_name(c.state);
  if (spec.members & kObject) j["object"] = c.object;
  if (spec.members & kSound) j["sound"] = c.sound;
  if (spec.members & kValue) {
    switch (spec.unit) {
      case Unit::Count:
        if (c.value == std::floor(c.value) && std::abs(c.value) < 9.0e15) j["value"] = static_cast<std::int64_t>(c.value);
        else j["value"] = c.value;
        break;
      case Unit::Degrees: j["value"] = degrees_for_document(c.value); break;
      case Unit::Dof: j["value"] = dof_to_doc(scene, c.dof_chain, c.dof_index, c.value); break;
      default: j["value"] = c.value;
    }
  }
  return j;
}

json result_json(const sim::TaskResult& x) {
  json j{{"type", sim::task_result_type_name(x.type)}};
  const ResultSpec spec = result_spec(x.type);
  const auto has = [&](Member m) { return (spec.members & m) != 0; };
  if (has(kMessage) && (!(spec.optional & kMessage) || !x.message.empty())) j["message"] = x.message;
  if (has(kState)) j["state"] = sim::task_state_name(x.state);
  if (has(kRule)) j["rule"] = x.rule;
  if (has(kIkChain)) j["ik_chain"] = x.ik_chain;
  if (has(kPoiSet) && (!(spec.optional & kPoiSet) || !x.poi_set.empty())) j["poi_set"] = x.poi_set;
  if (has(kDuration)) j["duration_s"] = x.duration_s;
  if (has(kPose) && (!(spec.optional & kPose) || !x.pose.empty())) j["pose"] = x.pose;
  if (has(kDofChain)) j["dof_chain"] = x.dof_chain;
  if (has(kConfiguration)) j["configuration"] = x.configuration;
  if (has(kBone) && (!(spec.optional & kBone) || !x.bone.empty())) j["bone"] = x.bone;
  if (has(kObject) && (!(spec.optional & kObject) || !x.object.empty())) j["object"] = x.object;
  if (has(kPoi)) j["poi"] = x.poi;
  if (has(kPosition)) j["position"] = x.position_m;
  return j;
}

json task_json(const sim::TaskDescription& t, const sim::SceneDescription* scene) {
  json j{{"name", t.name}};
  if (t.target_time_s) j["target_time_s"] = *t.target_time_s;
  if (!t.children.empty()) {
    json children = json::array();
    for (const sim::TaskDescription& c : t.children) children.push_back(task_json(c, scene));
    j["children"] = std::move(children);
    return j;
  }
  json rules = json::array();
  for (const sim::TaskRule& r : t.rules) {
    json conditions = json::array(), results = json::array();
    for (const sim::TaskCondition& c : r.conditions) conditions.push_back(condition_json(c, scene));
    for (const sim::TaskResult& x : r.results) results.push_back(result_json(x));
    rules.push_back({{"name", r.name}, {"conditions", std::move(conditions)}, {"results", std::move(results)}});
  }
  j["rules"] = std::move(rules);
  return j;
}

}  // namespace

std::span<const std::string_view> task_condition_type_names() { return kConditions; }
std::span<const std::string_view> task_result_type_names() { return kResults; }
std::span<const std::string_view> action_type_names() { return kActions; }
std::span<const std::string_view> task_state_names() { return kStates; }
std::span<const std::string_view> ik_method_names() { return kMethods; }
std::span<const std::string_view> reference_arm_names() { return kArms; }

sim::PoseDescription parse_joint_angles_deg(const json& value, const std::string& p, ErrorCollector& errors) {
  sim::PoseDescription pose;
  if (!value.is_object()) {
    errors.add(p, "must be an object {\"JOINT_NAME\": [deg per DoF]}");
    return pose;
  }
  for (const auto& [joint, angles] : value.items()) {
    const std::string jp = pointer_append(p, joint);
    const int j = skeleton().find_joint(joint);
    if (j < 0) {
      errors.add(jp, "unknown joint \"" + joint + "\": not a joint of the seed's skeleton (e.g. RightShoulder_joint; see the skeleton document)");
      continue;
    }
    const std::size_t n = skeleton().joints[static_cast<std::size_t>(j)].dofs.size();
    if (!angles.is_array() || angles.size() != n) {
      errors.add(jp, "must be an array of " + std::to_string(n) + " angle" + (n == 1 ? "" : "s") + " (deg), one per DoF of " + joint);
      continue;
    }
    std::vector<double> rad(n, 0.0);
    bool ok = true;
    for (std::size_t i = 0; i < n; ++i)
      if (read_number(angles[i], pointer_append(jp, i), errors, rad[i], {.unit = "deg"})) rad[i] = sim::deg_to_rad(rad[i]);
      else ok = false;
    if (ok) pose[joint] = std::move(rad);
  }
  return pose;
}

json joint_angles_to_json(const sim::PoseDescription& pose) {
  json j = json::object();
  for (const auto& [joint, angles] : pose) {
    json a = json::array();
    for (double v : angles) a.push_back(degrees_for_document(v));
    j[joint] = std::move(a);
  }
  return j;
}

sim::ScenarioDescription parse_scenario(const json& document, const std::string& base, ErrorCollector& errors,
                                        const sim::SceneDescription* scene) {
  sim::ScenarioDescription s;
  ErrorCollector found;  // this document's errors, to hide the semantic errors they cause
  Context ctx{found, scene, {}, {}, {}};
  const ObjectReader r(document, base, found, {"reference_arm", "ik_chains", "poses", "root"});
  if (r.is_object()) {
    std::size_t arm = 0;
    if (r.choice("reference_arm", kArms, "reference arm", arm)) s.reference_arm = arm == 0 ? sim::Side::Right : sim::Side::Left;
    std::set<std::string> chain_seen;
    for_each_item(r, "ik_chains", false, [&](const json& v, const std::string& p) {
      s.ik_chains.push_back(parse_ik_chain(v, p, ctx));
      const std::string& name = s.ik_chains.back().name;
      if (!name.empty() && !chain_seen.insert(name).second) found.add(p + "/name", "duplicate ik-chain name \"" + name + "\"");
    });
    if (const json* poses = r.find("poses")) {
      const std::string pp = r.pointer("poses");
      if (!poses->is_object()) {
        found.add(pp, "must be an object {\"NAME\": {\"JOINT_NAME\": [deg per DoF]}}");
      } else {
        for (const auto& [name, pose] : poses->items()) s.poses[name] = parse_joint_angles_deg(pose, pointer_append(pp, name), found);
      }
    }
    if (const json* root = r.require("root")) s.root = parse_task(*root, r.pointer("root"), ctx, 0);
    else ctx.broken.push_back(r.pointer("root"));

    // The semantic checks: the task tree's structure, then the names the avatar and the scene know.
    std::vector<FieldError> semantic;
    for (const sim::ScenarioError& e : sim::scenario_errors(s, base)) {
      std::string message = e.what();
      if (message.rfind(e.field() + ": ", 0) == 0) message.erase(0, e.field().size() + 2);
      semantic.push_back({e.field(), std::move(message)});
    }
    NameChecker names{scene, chain_names(s), {}};
    names.task(s.root, base + "/root");
    for (FieldError& e : names.errors) semantic.push_back(std::move(e));

    std::vector<FieldError> kept;
    for (FieldError& e : semantic) {
      const auto inside = [&](const std::string& b) { return within(e.pointer, b); };
      const auto task_itself = [&](const std::string& t) { return e.pointer == t || within(e.pointer, t + "/rules"); };
      if (hidden_by(found, e.pointer) || std::any_of(ctx.broken.begin(), ctx.broken.end(), inside) ||
          std::any_of(ctx.broken_tasks.begin(), ctx.broken_tasks.end(), task_itself))
        continue;
      e.pointer = at_action(e.pointer, ctx.actions);
      if (std::find(kept.begin(), kept.end(), e) == kept.end()) kept.push_back(std::move(e));
    }
    for (FieldError& e : kept) found.add(std::move(e));
  }
  for (const FieldError& e : found.errors()) errors.add(e);
  return s;
}

sim::ScenarioDescription parse_scenario(const json& document, const std::string& base_pointer, const sim::SceneDescription* scene) {
  ErrorCollector errors;
  sim::ScenarioDescription s = parse_scenario(document, base_pointer, errors, scene);
  errors.throw_if_any();
  return s;
}

json scenario_to_json(const sim::ScenarioDescription& s, const sim::SceneDescription* scene) {
  json chains = json::array();
  for (const sim::IkChainSpec& c : s.ik_chains) {
    json effectors = json::array();
    for (const sim::IkEffectorSpec& e : c.effectors) effectors.push_back({{"name", e.name}, {"poi", e.poi}});
    json j{{"name", c.name}, {"root_joint", c.root_joint}, {"effectors", std::move(effectors)}};
    if (c.method == sim::IkMethod::Numerical) j["method"] = kMethods[0];
    if (c.method == sim::IkMethod::Analytical) j["method"] = kMethods[1];
    chains.push_back(std::move(j));
  }
  json poses = json::object();
  for (const auto& [name, pose] : s.poses) poses[name] = joint_angles_to_json(pose);
  return {{"reference_arm", s.reference_arm == sim::Side::Left ? kArms[1] : kArms[0]},
          {"ik_chains", std::move(chains)},
          {"poses", std::move(poses)},
          {"root", task_json(s.root, scene)}};
}

}  // namespace veritas::api
