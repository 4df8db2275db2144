// WorkerPool: the one pool of worker threads that runs independent simulations (sweep
// points, `check`'s scenarios): n tasks handed out in index order to `jobs` threads, each task
// run once. Results must not depend on the number of workers: tasks write only their own slot.
#pragma once

#include <atomic>
#include <csignal>
#include <cstddef>
#include <functional>

#include "baleka/scenario/stop_token.hpp"

namespace baleka {

struct PoolOptions {
  int jobs = 0;    // threads; 0: all cores
  StopToken stop;  // requested: hand out no more
};

// The number of workers `jobs` asks for (0: the machine's cores), at most n, at least 1.
int worker_count(int jobs, std::size_t n);

// Runs task(i) for i in [0, n) on the pool and returns how many were started. An exception
// from a task stops the hand-out; the first one is rethrown once every worker has finished.
std::size_t run_parallel(std::size_t n, const std::function<void(std::size_t)>& task,
                         const PoolOptions& o = {});

}  // namespace baleka
