#pragma once
/// @file
/// A compact binary encoding of one RunResult, to carry finished runs between processes (the MPI
/// campaign's worker ranks send each run to rank 0, which commits it). Every field, NaNs and
/// signed zeros included, round-trips bitwise, so a run computed on another rank enters the
/// results file exactly as one computed locally.
///
/// The bytes are the host's native representation (no byte swapping): both ends must be the same
/// build, which the MPI campaign checks before handing out work. A leading tag and the shape of
/// every matrix are checked on decode, so a message of another layout is refused, never misread.

#include "navmc/run/run_record.hpp"

#include <string>
#include <string_view>

namespace navmc::mc {

/// Append the encoding of `run` to `out`.
void encode_run_result(const RunResult& run, std::string& out);
/// The encoding of `run`.
std::string encode_run_result(const RunResult& run);
/// Decode one RunResult that fills `bytes` exactly.
/// @throws std::runtime_error on a truncated, oversized or foreign message
RunResult decode_run_result(std::string_view bytes);

}  // namespace navmc::mc
