#pragma once

// Parallel loops over index ranges (oneTBB underneath), with a process-wide thread limit that
// the command line sets from --threads.

#include <cstddef>
#include <functional>

namespace bodies {

// Limits the worker threads used by ParallelFor (0 = all hardware threads). Lives as long as the
// returned object; create one in main().
class ThreadLimit {
 public:
  explicit ThreadLimit(int threads);
  ~ThreadLimit();
  ThreadLimit(const ThreadLimit&) = delete;
  ThreadLimit& operator=(const ThreadLimit&) = delete;

 private:
  void* control_ = nullptr;
};

// Calls body(begin, end) on disjoint chunks covering [0, count); chunks hold at least `grain`
// indices. Runs inline when count <= grain.
void ParallelFor(std::size_t count, std::size_t grain,
                 const std::function<void(std::size_t, std::size_t)>& body);

}  // namespace bodies
