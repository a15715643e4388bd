#pragma once
// The operator's prompts of a batch, asked once for all its runs (docs/batch.md: one operator,
// one table, several units): the first run to reach a prompt asks its face, the others wait for
// that answer and take it as theirs. Each run records the answer with itself.
#include <condition_variable>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>

#include "harness/run/run_events.hpp"

namespace hilt::run {

class PromptsOnce {
 public:
  // The answer to `message` (a prompt is asked at most once per batch: the same text again is
  // the same step of the same procedure), asking with `ask` when no run has asked yet.
  PromptReply ask(const std::string& message, const std::function<PromptReply()>& ask) {
    std::unique_lock<std::mutex> lock(mutex_);
    auto [it, first] = answers_.try_emplace(message);
    if (!first) {
      changed_.wait(lock, [&] { return it->second.has_value(); });
      return *it->second;
    }
    lock.unlock();
    PromptReply reply;
    try {
      reply = ask();
    } catch (...) {
      reply.cannot_ask = "the prompt \"" + message + "\" could not be asked";
      settle(it->second, reply);
      throw;
    }
    settle(it->second, reply);
    return reply;
  }

 private:
  void settle(std::optional<PromptReply>& slot, const PromptReply& reply) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      slot = reply;
    }
    changed_.notify_all();
  }

  std::mutex mutex_;
  std::condition_variable changed_;
  std::map<std::string, std::optional<PromptReply>> answers_;
};

}  // namespace hilt::run
