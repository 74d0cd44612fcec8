#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "trimo/eval/table.h"

namespace trimo {

// The clock-error columns of thesis Table 4.5 as trimo reproduces it: the
// frame count, the share of frames in each of the thesis's error ranges,
// the mean, p99 (of all frames and of those 2 s or more after connecting)
// and the maximum.
std::vector<EvalColumn> ClockErrorColumns();

// A row's fields for those columns (plus p50_ms, p99_ms, max_ms for
// --json) from the absolute clock error of every frame (seconds) and of
// the frames 2 s or more after connecting; both taken by copy and sorted.
// Quantiles by the tables' rule (LowerQuantileOfSorted).
nlohmann::json ClockErrorFields(std::vector<double> errors_s,
                                std::vector<double> steady_errors_s);

}  // namespace trimo
