#pragma once
// JSON form of the sampler's and the remesher's reports, for `bluedart sample --json`,
// `bluedart remesh --json / --report` and the tests.

#include <nlohmann/json.hpp>

#include "bluedart/core/attributes/attribute_transfer.h"
#include "bluedart/core/remesh/remesh.h"
#include "bluedart/core/sampler.h"

namespace bluedart::cli {

/// The report as one JSON object: counts (total and per class), subdivision level, M_sub
/// size, passes, radius figures, input check counts and per-stage milliseconds.
nlohmann::json report_to_json(const core::SampleReport& report);

/// The remesh report as one JSON object: vertex and face counts, the angle histogram
/// (18 bins of 10 degrees) with min/max and the counts below 30 degrees, the Hausdorff
/// distance (absolute and over the diagonal), the repairs, flips, topology of input and
/// output, per-phase milliseconds, and the sampling run's report under "sampling".
nlohmann::json remesh_report_to_json(const core::RemeshReport& report);

/// The attribute stage's report: {"written": [names], "texture_lookups", "warnings", "ms"}.
nlohmann::json attribute_report_to_json(const core::AttributeReport& report);

}  // namespace bluedart::cli
