#pragma once
/// \file The one mapping of a core spectral analysis onto the wire spectrum document
/// (proto::Spectrum, JSON by proto::to_json): what `GET /v1/jobs/{id}/spectrum` serves and what
/// `bluedart analyze --json` and `bluedart sample --spectrum-json` write. A library of its own
/// (bluedart::spectrum_wire, core + proto only) so the CLI uses it without the HTTP server.

#include "bluedart/core/analysis/spectrum.h"
#include "bluedart/proto/spectrum.h"

namespace bluedart::server {

/// Wire spectrum of `spectrum`: every figure and curve per run and averaged, the report;
/// numbers that are not finite (a coverage ratio of +inf) become null. The grid_size^2 power
/// grids are included only when `include_power` (`bluedart analyze --power`).
proto::Spectrum to_wire(const core::Spectrum& spectrum, bool include_power = false);

}  // namespace bluedart::server
