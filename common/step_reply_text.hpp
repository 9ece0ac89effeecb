// The step/reset reply, written and read without building a JSON tree: the hot path of every step.
// Same JSON as step_result_to_json / step_result_from_json (json_codec.hpp), which stay the reference.
#pragma once

#include <string>
#include <string_view>

#include "env_types.hpp"

namespace lc {

// Appends the ok reply {"status":"ok","type":type, ...step fields...} to out. Infinite TTCs (and any
// non-finite number) are written as null.
void write_step_reply(std::string& out, const StepResult& result, const char* type);

// Reads an ok reset/step reply into result in one pass. Returns false, leaving the diagnosis to the
// tree decoder, when the payload is anything else: an error reply, a missing, ill-typed or repeated field,
// an integer field outside int, bad JSON.
bool try_read_step_reply(std::string_view payload, StepResult& result);

}  // namespace lc
