// What a stage design optimises, as enums with one name table each (support/named_enum.hpp):
// the objective (MultiUavStage::objective, design.objective), the scaling of the weighted
// objective (::scaling, design.scaling) and the sensing term over several targets
// (::target_objective, design.target_objective), and the horizon a mission designs each stage
// over (design.horizon, estimation/mission.hpp), and what a robust design minimises
// (design.robust_criterion). problems/model/multi_uav_stage_nlp.hpp defines what the first three
// and the last mean. The scenario keys' choices, every parser and every writer read these
// tables.
#pragma once

#include <array>
#include <string_view>
#include <utility>

#include "isac/support/named_enum.hpp"

namespace isac {

enum class DesignObjective {
  weighted,    // eta C - (1 - eta) R in the scaling's units
  rate_floor,  // min C subject to R >= R_min
  crb_cap,     // max R subject to C <= C_max
};
constexpr std::array<std::pair<DesignObjective, std::string_view>, 3> enum_names(DesignObjective) {
  return {{{DesignObjective::weighted, "weighted"},
           {DesignObjective::rate_floor, "rate-floor"},
           {DesignObjective::crb_cap, "crb-cap"}}};
}

enum class ObjectiveScaling {
  paper,      // the paper's units: m^2 and the bandwidth
  reference,  // both terms relative to the stage's straight start paths (clarification 3)
  log,        // eta ln C - (1 - eta) ln R
};
constexpr std::array<std::pair<ObjectiveScaling, std::string_view>, 3> enum_names(
    ObjectiveScaling) {
  return {{{ObjectiveScaling::paper, "paper"},
           {ObjectiveScaling::reference, "reference"},
           {ObjectiveScaling::log, "log"}}};
}

// The sensing term C over the targets' CRB~_j.
enum class TargetObjective {
  sum,    // sum_j CRB~_j
  worst,  // max_j CRB~_j (an epigraph variable)
};
constexpr std::array<std::pair<TargetObjective, std::string_view>, 2> enum_names(TargetObjective) {
  return {{{TargetObjective::sum, "sum"}, {TargetObjective::worst, "worst"}}};
}

// The horizon of a mission's stage designs (estimation/mission.hpp, docs/METHODS.md "Mission-level
// design").
enum class DesignHorizon {
  stage,    // each stage alone, the later stages never enter (the paper's Algorithm 1)
  mission,  // each stage with a forecast tail of every waypoint the energy left still buys
};
constexpr std::array<std::pair<DesignHorizon, std::string_view>, 2> enum_names(DesignHorizon) {
  return {{{DesignHorizon::stage, "stage"}, {DesignHorizon::mission, "mission"}}};
}

// What a robust design (design.robust = K > 0) makes of its K points p_k of the targets'
// posterior, per target: the CRB~ of their mean information, tr((mean_k F(p_k))^-1) (a Bayesian,
// van Trees-like bound), or their mean CRB~, mean_k tr(F(p_k)^-1) (a K-point approximation of
// the expected CRB at a truth drawn from that posterior); each F(p_k) with its own earlier
// information.
enum class RobustCriterion {
  mean_information,  // CRB~ of the mean FIM over the points
  expected_crb,      // the mean over the points of each point's CRB~
};
constexpr std::array<std::pair<RobustCriterion, std::string_view>, 2> enum_names(RobustCriterion) {
  return {{{RobustCriterion::mean_information, "mean-information"},
           {RobustCriterion::expected_crb, "expected-crb"}}};
}

}  // namespace isac
