// The per-step CSV of rollouts and evaluation traces: one row per observation (the reset as step 0).
#pragma once

#include <cstdint>
#include <ostream>
#include <string>

#include "env_types.hpp"

namespace lc {

// Appends v to out exactly (the shortest text that reads back as the same double); inf, -inf and nan as such.
void put_exact_number(std::string& out, double v);

// The CSV header line (no newline), columns in the order step_csv_row writes them.
std::string step_csv_header();

// One CSV row (no newline): episode index, seed, the action sent for this step (zero on the reset row)
// and the bridge's result. Infinite TTCs are written as "inf".
std::string step_csv_row(int episode, std::uint64_t seed, const Action& sent, const StepResult& result);

}  // namespace lc
