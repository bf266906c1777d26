#include "commands.hpp"

#include "veritas/api/skeleton_document.hpp"
#include "veritas/sim/skeleton.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <stdexcept>

namespace veritas::cli {

namespace {
double number_arg(const Args& args, std::size_t& i, const std::string& flag) {
  if (i + 1 >= args.size()) throw std::invalid_argument(flag + " needs a value");
  const std::string& v = args[++i];
  std::size_t used = 0;
  double x = 0;
  try {
    x = std::stod(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != v.size()) throw std::invalid_argument(flag + ": '" + v + "' is not a number");
  return x;
}
}  // namespace

int skeleton_command(const Args& args) {
  bool json_out = false;
  sim::Anthropometry body;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--json") {
      json_out = true;
    } else if (a == "--sex") {
      if (i + 1 >= args.size()) throw std::invalid_argument("--sex needs a value: male or female");
      const std::string& v = args[++i];
      if (v == "male") body.sex = sim::Anthropometry::Sex::Male;
      else if (v == "female") body.sex = sim::Anthropometry::Sex::Female;
      else throw std::invalid_argument("--sex: '" + v + "' is not one of: male, female");
    } else if (a == "--height-m") {
      body.height_m = number_arg(args, i, a);
    } else if (a == "--mass-kg") {
      body.mass_kg = number_arg(args, i, a);
    } else {
      throw std::invalid_argument("unknown option '" + a + "' (valid: --json, --sex, --height-m, --mass-kg)");
    }
  }
  const sim::Skeleton s = sim::build_skeleton(body);
  if (json_out) {
    std::cout << api::skeleton_document(s, sim::default_ik_chains()).dump(2) << '\n';
    return 0;
  }
  std::printf("skeleton for a %s body of %.2f m and %.1f kg: %zu bones, %zu joints (%d DoF), %zu PoIs\n\n",
              body.sex == sim::Anthropometry::Sex::Female ? "female" : "male", body.height_m, body.mass_kg, s.bones.size(),
              s.joints.size(), s.dof_count, s.pois.size());
  std::printf("%-22s %-12s %-8s %8s\n", "bone", "group", "shape", "mass kg");
  for (const sim::Bone& b : s.bones)
    std::printf("%-22s %-12s %-8s %8.3f\n", b.name.c_str(), std::string(sim::bone_group_name(b.group)).c_str(),
                std::string(sim::shape_kind_name(b.shape.kind)).c_str(), b.mass_kg);
  std::printf("\n%-22s %-12s %s\n", "joint", "child", "range of motion per DoF (deg)");
  for (const sim::Joint& j : s.joints) {
    std::printf("%-22s %-12.12s", j.name.c_str(), s.bones[static_cast<std::size_t>(j.child_bone)].name.c_str());
    for (const sim::Dof& d : j.dofs)
      std::printf(" %s [%.0f, %.0f]", d.name.c_str(), sim::rad_to_deg(d.min_rad), sim::rad_to_deg(d.max_rad));
    std::printf("\n");
  }
  return 0;
}

}  // namespace veritas::cli
