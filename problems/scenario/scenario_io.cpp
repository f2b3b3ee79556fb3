// The front door (load_scenario; scenario_io.hpp): defaults, the file, the overrides in order,
// validation, and a fleet that is the single-UAV model written in the single-UAV keys.
#include "isac/problems/scenario/scenario_io.hpp"

#include "isac/problems/model/fleet.hpp"

namespace isac {
namespace {

// A fleet that is the single-UAV model (fleet.hpp Fleet::single: one UAV serving user 0, one
// fixed user, one target) written in the single-UAV keys.
void to_single_uav_keys(Scenario& s) {
  if (s.fleet.empty() || !fleet_of(s).single()) return;
  if (!s.fleet.uavs.empty()) s.uav = static_cast<const UavParams&>(s.fleet.uavs[0]);
  if (!s.fleet.users.empty()) s.scene.user = s.fleet.users[0].position;
  if (!s.fleet.targets.empty()) {
    s.scene.target = s.fleet.targets[0].position;
    s.scene.target_guess = s.fleet.targets[0].guess;
  }
  s.fleet = FleetParams{};
}

}  // namespace

Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides) {
  Scenario s = path.empty() ? default_scenario() : load_scenario_file(path);
  for (const std::string& assignment : overrides) apply_override(s, assignment);
  validate_scenario(s);
  to_single_uav_keys(s);
  return s;
}

}  // namespace isac
