#include "baleka/scenario/worker_pool.hpp"

#include <algorithm>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace baleka {

int worker_count(int jobs, std::size_t n) {
  int j = jobs > 0 ? jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return std::max(1, std::min<int>(j, static_cast<int>(std::max<std::size_t>(1, n))));
}

std::size_t run_parallel(std::size_t n, const std::function<void(std::size_t)>& task,
                         const PoolOptions& o) {
  std::atomic<std::size_t> next{0}, started{0};
  std::atomic<bool> failed{false};
  std::exception_ptr first;
  std::mutex mu;
  auto worker = [&] {
    for (;;) {
      if (failed || o.stop.requested()) return;
      const std::size_t i = next++;
      if (i >= n) return;
      ++started;
      try {
        task(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        if (!first) first = std::current_exception();
        failed = true;
      }
    }
  };
  const int jobs = worker_count(o.jobs, n);
  if (jobs == 1) {
    worker();
  } else {
    std::vector<std::thread> pool;
    for (int j = 0; j < jobs; ++j) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
  }
  if (first) std::rethrow_exception(first);
  return started;
}

}  // namespace baleka
