#pragma once
// Work items 0..n-1 run on `jobs` threads and handed to the caller in index order,
// whatever finished first: a set of independent scenes is scored and printed exactly as
// one thread would, on every core.

#include <algorithm>
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

namespace scenecheck::harness {

/// Runs work(i) for i in [0, n) on min(jobs, n) threads (jobs <= 1: on this thread, one
/// after the other) and calls take(i, result) on this thread in order of i. At most
/// 2 x jobs results wait to be taken. An exception from work(i) is rethrown when i's
/// turn comes, after the items before it were taken; one from take stops the rest.
template <typename Result>
void RunInOrder(int n, int jobs, const std::function<Result(int)>& work,
                const std::function<void(int, Result&)>& take) {
  if (jobs <= 1 || n <= 1) {
    for (int i = 0; i < n; ++i) {
      Result r = work(i);
      take(i, r);
    }
    return;
  }
  struct Slot {
    std::optional<Result> result;
    std::exception_ptr error;
  };
  std::mutex mutex;
  std::condition_variable changed;
  std::vector<Slot> slots(static_cast<std::size_t>(n));
  int next = 0, taken = 0;
  bool stop = false;
  auto worker = [&] {
    for (;;) {
      int i;
      {
        std::unique_lock<std::mutex> lock(mutex);
        changed.wait(lock, [&] { return stop || next >= n || next < taken + 2 * jobs; });
        if (stop || next >= n) return;
        i = next++;
      }
      Slot s;
      try {
        s.result.emplace(work(i));
      } catch (...) {
        s.error = std::current_exception();
      }
      {
        std::lock_guard<std::mutex> lock(mutex);
        slots[static_cast<std::size_t>(i)] = std::move(s);
      }
      changed.notify_all();
    }
  };
  std::vector<std::thread> threads;
  for (int j = 0; j < std::min(jobs, n); ++j) threads.emplace_back(worker);
  std::exception_ptr error;
  for (int i = 0; i < n && !error; ++i) {
    Slot s;
    {
      std::unique_lock<std::mutex> lock(mutex);
      Slot& slot = slots[static_cast<std::size_t>(i)];
      changed.wait(lock, [&] { return slot.result.has_value() || slot.error; });
      s = std::move(slot);
      slot = Slot();
      taken = i + 1;
    }
    changed.notify_all();
    if (s.error) {
      error = s.error;
      break;
    }
    try {
      take(i, *s.result);
    } catch (...) {
      error = std::current_exception();
    }
  }
  {
    std::lock_guard<std::mutex> lock(mutex);
    stop = true;
  }
  changed.notify_all();
  for (std::thread& t : threads) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace scenecheck::harness
