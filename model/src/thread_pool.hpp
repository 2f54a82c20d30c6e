#pragma once
// A fixed set of worker threads that run `tasks` indices of one job in
// parallel; the calling thread works too. Nothing is allocated per job, so the
// engine can use it on every step without touching the heap.
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

namespace mapfw::model {

class ThreadPool {
 public:
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return static_cast<int>(workers_.size()) + 1; }

  // Calls fn(task, worker) for every task in [0, tasks); worker in [0, size()).
  // Returns when all calls have returned. fn must not throw.
  template <class F>
  void run(int tasks, F& fn) {
    dispatch(tasks, &fn, [](void* f, int task, int worker) { (*static_cast<F*>(f))(task, worker); });
  }

 private:
  using Trampoline = void (*)(void*, int, int);
  void dispatch(int tasks, void* fn, Trampoline call);
  void work(int worker);
  void drain(int worker);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, finished_;
  uint64_t generation_ = 0;
  int busy_ = 0;
  bool stop_ = false;
  // The current job.
  void* fn_ = nullptr;
  Trampoline call_ = nullptr;
  int tasks_ = 0;
  std::atomic<int> next_{0};
};

}  // namespace mapfw::model
