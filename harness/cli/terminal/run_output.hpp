#pragma once
// How a finished run looks on a terminal, and the exit code it gives: the verdict table (every
// measurement with a limit: value, limit, verdict), the verdict line and the paths.
#include <ostream>

#include "core/verdict.hpp"
#include "harness/run/run_job.hpp"
#include "procedures/engine.hpp"

namespace hilt::terminal {

// 0 pass, 1 fail, 2 abort or error (the engine never ends a run running or interrupted).
int exit_code_for(RunStatus status) noexcept;

// The verdict table of a run: every measurement with a limit, its value, limit and verdict.
void print_verdict_table(const procedures::RunResult& result, std::ostream& out);

// The run's heading, its verdict table, the verdict line (PASS, FAIL: why, ABORTED: why, ERROR:
// why) and the paths to its captures, report and database record.
void print_run_outcome(const run::RunOutcome& outcome, std::ostream& out);

// A batch's table, one line a socket (socket, unit, run, verdict line) and the batch's line.
void print_batch_outcome(const run::BatchOutcome& batch, std::ostream& out);

}  // namespace hilt::terminal
