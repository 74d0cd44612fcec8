#pragma once

#include <cstddef>
#include <thread>
#include <vector>

namespace trimo {

// Runs fn(i) for i in [0, n) on two threads (the machines the evaluations
// are measured on have two cores), i interleaved between them.
template <typename F>
void ParallelFor(size_t n, F&& fn) {
  std::vector<std::thread> threads;
  for (size_t w = 0; w < 2; ++w) {
    threads.emplace_back([&, w]() {
      for (size_t i = w; i < n; i += 2) fn(i);
    });
  }
  for (auto& t : threads) t.join();
}

}  // namespace trimo
