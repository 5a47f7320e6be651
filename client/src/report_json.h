#pragma once
// JSON form of the sampler's report, shared by `bluedart sample --json` and the tests.

#include <nlohmann/json.hpp>

#include "bluedart/core/attributes/attribute_transfer.h"
#include "bluedart/core/sampler.h"

namespace bluedart::cli {

/// The report as one JSON object: counts (total and per class), subdivision level, M_sub
/// size, passes, radius figures, input check counts and per-stage milliseconds.
nlohmann::json report_to_json(const core::SampleReport& report);

/// The attribute stage's report: {"written": [names], "texture_lookups", "warnings", "ms"}.
nlohmann::json attribute_report_to_json(const core::AttributeReport& report);

}  // namespace bluedart::cli
