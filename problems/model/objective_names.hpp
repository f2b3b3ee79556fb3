// The names of a stage design's objectives and scalings (MultiUavStage::objective, ::scaling;
// problems/model/multi_uav_stage_nlp.hpp defines what each means). One list of each: the
// scenario keys' choices (design.objective, design.scaling) and every check are built from them.
#pragma once

#include <string>
#include <vector>

namespace isac {

const std::vector<std::string>& design_objectives();   // weighted, rate-floor, crb-cap
const std::vector<std::string>& objective_scalings();  // paper, reference, log

}  // namespace isac
