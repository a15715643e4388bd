#pragma once
// What the run engine tells the face that started a run (the CLI's terminal, the operator's panel)
// and what it asks of it (one engine, many faces: docs/architecture.md): progress and step events,
// the operator's answers to the procedure's prompts, an abort the operator asks for. Called on the
// engine's thread; the engine knows nothing of terminals or HTTP. Who answered and who aborted, and
// from where, is recorded with the run (db run_events).
#include <optional>
#include <string>
#include <vector>

#include "db/records.hpp"
#include "procedures/engine.hpp"

namespace hilt::run {

// Someone who acts on a run: the operator's name and where they act from ("terminal", the panel
// client's address).
struct Actor {
  std::string name;
  std::string client;
};

struct PromptReply {
  procedures::PromptAnswer answer = procedures::PromptAnswer::kAbort;
  Actor by;
  // Set when the face could not ask at all (a terminal face without a terminal): the run aborts
  // with this reason, and no answer is recorded.
  std::string cannot_ask;
};

// The run as recorded, before its first step.
struct RunStarted {
  db::RunId run = 0;
  std::string procedure;  // name
  std::string procedure_version;
  std::vector<std::string> steps;  // names, in order
  std::string unit_serial;
  std::string operator_name;
  std::string station;
};

struct RunOutcome;

class RunEvents : public procedures::Progress {
 public:
  // The run's row exists; nothing has moved yet.
  virtual void run_started(const RunStarted&) {}
  // Whether this face answers the procedure's prompts (otherwise they are skipped, as in CI).
  virtual bool interactive() const { return false; }
  // Blocks until the operator answers; an abort asked for meanwhile answers kAbort by its actor.
  virtual PromptReply prompt(const std::string& /*message*/) { return {}; }
  // Polled at every engine poll: an abort an operator asked for (the run then ends `aborted`).
  virtual std::optional<Actor> abort_requested() { return std::nullopt; }
  // A line for the station's log, outside any step: the run recorded, runs found interrupted, the
  // report or the fleet upload failing.
  virtual void log(const std::string& /*line*/) {}
  // The run is finished and recorded, its report written (the fleet upload comes after).
  virtual void run_finished(const RunOutcome&) {}
};

}  // namespace hilt::run
