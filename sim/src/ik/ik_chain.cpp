#include "veritas/sim/ik_chain.hpp"

#include <algorithm>
#include <set>

namespace veritas::sim {

namespace {
std::string joint_name(const Skeleton& s, int j) { return s.joints[static_cast<std::size_t>(j)].name; }
}  // namespace

IkChain compile_ik_chain(const Skeleton& skeleton, const IkChainSpec& spec) {
  IkChain chain;
  chain.name = spec.name;
  chain.method = spec.method;
  chain.root_joint = skeleton.find_joint(spec.root_joint);
  if (chain.root_joint < 0) throw IkChainError("/root_joint", "unknown joint '" + spec.root_joint + "'");
  if (spec.effectors.empty()) throw IkChainError("/effectors", "an ik-chain needs at least one end effector");

  // Effectors: PoIs (which never have children) or points on bones.
  std::vector<int> effector_joints;
  for (std::size_t e = 0; e < spec.effectors.size(); ++e) {
    const IkEffectorSpec& es = spec.effectors[e];
    const std::string at = "/effectors/" + std::to_string(e);
    IkChain::Effector eff;
    eff.name = es.name.empty() ? (es.poi.empty() ? es.bone : es.poi) : es.name;
    if (!es.poi.empty()) {
      const int p = skeleton.find_poi(es.poi);
      if (p < 0) throw IkChainError(at + "/poi", "unknown point of interest '" + es.poi + "'");
      eff.bone = skeleton.pois[static_cast<std::size_t>(p)].bone;
      eff.offset_m = skeleton.pois[static_cast<std::size_t>(p)].offset_m + es.offset_m;
    } else {
      eff.bone = skeleton.find_bone(es.bone);
      if (eff.bone < 0) throw IkChainError(at + "/bone", "unknown bone '" + es.bone + "' (give a poi or a bone)");
      eff.offset_m = es.offset_m;
    }
    if (!eff.offset_m.allFinite()) throw IkChainError(at + "/offset_m", "offset must be finite");
    const int parent = skeleton.joint_of_bone(eff.bone);
    if (parent < 0 || !skeleton.joint_is_ancestor(chain.root_joint, parent))
      throw IkChainError(at, "effector '" + eff.name + "' is not below the chain's root " + spec.root_joint +
                                 ": its parent must be an ik-joint");
    effector_joints.push_back(parent);
    chain.effectors.push_back(eff);
  }

  std::set<int> members;
  if (spec.joints.empty()) {
    for (int j : effector_joints)
      for (int k = j; k >= 0; k = skeleton.joints[static_cast<std::size_t>(k)].parent_joint) {
        members.insert(k);
        if (k == chain.root_joint) break;
      }
  } else {
    for (std::size_t i = 0; i < spec.joints.size(); ++i) {
      const int j = skeleton.find_joint(spec.joints[i]);
      if (j < 0) throw IkChainError("/joints/" + std::to_string(i), "unknown joint '" + spec.joints[i] + "'");
      if (!members.insert(j).second) throw IkChainError("/joints/" + std::to_string(i), "joint listed twice: " + spec.joints[i]);
    }
    members.insert(chain.root_joint);
    // One root, all connected: every ik-joint but the root has its parent joint in the chain.
    for (std::size_t i = 0; i < spec.joints.size(); ++i) {
      const int j = skeleton.find_joint(spec.joints[i]);
      if (j == chain.root_joint) continue;
      if (!skeleton.joint_is_ancestor(chain.root_joint, j))
        throw IkChainError("/joints/" + std::to_string(i),
                           spec.joints[i] + " is not below the root " + spec.root_joint + ": an ik-chain has one root");
      const int parent = skeleton.joints[static_cast<std::size_t>(j)].parent_joint;
      if (!members.count(parent))
        throw IkChainError("/joints/" + std::to_string(i), spec.joints[i] + " is not connected to the chain: its parent " +
                                                               joint_name(skeleton, parent) + " is not an ik-joint");
    }
    for (std::size_t e = 0; e < effector_joints.size(); ++e)
      if (!members.count(effector_joints[e]))
        throw IkChainError("/effectors/" + std::to_string(e), "the parent joint " + joint_name(skeleton, effector_joints[e]) +
                                                                   " of effector '" + chain.effectors[e].name + "' is not an ik-joint");
  }

  // Skeleton order is topological, so sorting by index keeps the hierarchy (parents first).
  chain.joints.assign(members.begin(), members.end());
  int dof = 0;
  for (int j : chain.joints) {
    const int parent = skeleton.joints[static_cast<std::size_t>(j)].parent_joint;
    const auto it = std::find(chain.joints.begin(), chain.joints.end(), parent);
    chain.parent_in_chain.push_back(j == chain.root_joint || it == chain.joints.end()
                                        ? -1
                                        : static_cast<int>(it - chain.joints.begin()));
    chain.first_dof.push_back(dof);
    dof += static_cast<int>(skeleton.joints[static_cast<std::size_t>(j)].dofs.size());
  }
  chain.dof_count = dof;
  for (std::size_t e = 0; e < chain.effectors.size(); ++e) {
    const auto it = std::find(chain.joints.begin(), chain.joints.end(), effector_joints[e]);
    chain.effectors[e].chain_joint = static_cast<int>(it - chain.joints.begin());
  }

  // 3-2-2 (Table 4/5): three joints in a line with 3, 2, 2 DoF and one effector on the last.
  const auto dofs = [&](std::size_t i) { return skeleton.joints[static_cast<std::size_t>(chain.joints[i])].dofs.size(); };
  chain.three_two_two_ = chain.joints.size() == 3 && chain.effectors.size() == 1 && dofs(0) == 3 && dofs(1) == 2 &&
                         dofs(2) == 2 && chain.parent_in_chain[1] == 0 && chain.parent_in_chain[2] == 1 &&
                         chain.effectors[0].chain_joint == 2;
  if (spec.method == IkMethod::Analytical && !chain.three_two_two_)
    throw IkChainError("/method", "analytical IK needs the 3-2-2-DoF structure of Table 5 (three joints with 3, 2 and 2 DoF, one effector)");
  return chain;
}

std::vector<IkChainSpec> default_ik_chains() {
  std::vector<IkChainSpec> chains;
  for (const std::string side : {"Left", "Right"}) {
    std::string lower = side == "Left" ? "left" : "right";
    chains.push_back({lower + "_arm", side + "Shoulder_joint", {}, {{side + "Palm", side + "Palm", "", Vec3::Zero()}}, IkMethod::Analytical});
    chains.push_back({lower + "_leg", side + "UpperLeg_joint", {}, {{side + "FootCenter", side + "FootCenter", "", Vec3::Zero()}}, IkMethod::Analytical});
    chains.push_back({lower + "_arm_index", side + "Shoulder_joint", {}, {{side + "IndexFingertip", side + "IndexFingertip", "", Vec3::Zero()}}, IkMethod::Numerical});
    chains.push_back({lower + "_body_index", "LowerTorso_joint", {}, {{side + "IndexFingertip", side + "IndexFingertip", "", Vec3::Zero()}}, IkMethod::Numerical});
  }
  return chains;
}

}  // namespace veritas::sim
