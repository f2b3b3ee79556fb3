// Start paths of one UAV's stage, by family: where a design starts (problems/model/fleet_paths.hpp
// gives every UAV of a fleet its path of the family and keeps them apart).
//
// A path has N_m waypoints from the stage start, keeps the speed limit and the box, and fits the
// energy budget whenever any path does (when its own flight costs too much, every segment is flown
// at the power-minimising speed towards its goal instead: the least energy of N_m waypoints).
#pragma once

#include <string>
#include <vector>

#include "isac/problems/model/isac_model.hpp"

namespace isac {

// What a start path depends on: the UAV's stage start s(0) (m), N_m, its budget E_m (J), the
// target estimate it aims at (m) and the speed Vstr of the straight path (m/s). The user is
// ModelConstants::user.
struct UavStageStart {
  Vec2 start{};
  int n_waypoints = 0;
  double energy_budget_j = 0.0;
  Vec2 target_estimate{};
  double vstr_mps = 20.0;
};

// The families (design.starts' choices are built from this one list):
//   "straight"  eq. (60) with clarification 2: from the start towards the midpoint m of the target
//               estimate and the user, s0(i) = start + min(i Vstr Tf, L) u, except that
//               waypoints past m move back and forth along u at the power-minimising speed
//               instead of standing on m (a project rule: a zero velocity makes the SCA's
//               lifting degenerate, see start_paths.cpp); the default
//   "user"      towards the user, then back and forth near it
//   "estimate"  towards the target estimate, then back and forth near it
//   "loop"      towards the estimate, then round a circle of radius H about it at the
//               power-minimising speed (hovering points spread in angle: a well-posed FIM)
const std::vector<std::string>& start_families();

// Throws std::invalid_argument naming the valid families for an unknown one.
std::vector<Vec2> start_path(const ModelConstants& k, const UavStageStart& stage,
                             const std::string& family);

}  // namespace isac
