// Shared test fixtures: the constants and stages that many tests start from, and the small
// comparisons they make. One definition each, so a test file says only what it tests.
//
//  - default_constants(): the model constants of the embedded default scenario (Tables I, II).
//  - first_stage(): stage 1 of the default scenario (the single UAV's StageSetup).
//  - distance, relative, mirrored, contains: the geometric and numeric helpers.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>

#include "isac/problems/model/isac_model.hpp"
#include "isac/problems/model/stage.hpp"
#include "isac/problems/scenario/scenario.hpp"

namespace isac::test {

inline ModelConstants default_constants() { return ModelConstants::from(default_scenario()); }

// Stage 1 of the default scenario: from the base with all the energy, N = design.n_stage.
inline StageSetup first_stage() { return first_stage_setup(default_scenario()); }

inline double distance(const Vec2& a, const Vec2& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1]);
}

// |a - b| / |b| (b = 0: |a - b| / 1e-300).
inline double relative(double a, double b) {
  return std::abs(a - b) / std::max(std::abs(b), 1e-300);
}

// The mirror image x -> Lx - x of a point.
inline Vec2 mirrored(const Vec2& p, double lx) { return {lx - p[0], p[1]}; }

inline bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

}  // namespace isac::test
