#pragma once
// Reading ahead: a producer thread computes items 0, 1, 2, ... (e.g. decodes the next image files)
// into a small bounded queue while the caller works on the current one (the detector's forward
// pass), so file reading and JPEG decoding overlap the network instead of adding to it. Items come
// out in order, each exactly as the producer made it, so the results are those of reading in the
// loop. An exception in the producer is rethrown by next() at that item.
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>

namespace gapf::pipeline {

template <class T>
class Prefetcher {
 public:
  // make(i) for i = 0 .. count-1, at most `depth` items ahead of the consumer.
  Prefetcher(std::size_t count, std::function<T(std::size_t)> make, std::size_t depth = 2)
      : count_(count), depth_(depth < 1 ? 1 : depth), make_(std::move(make)), worker_([this] { run(); }) {}

  ~Prefetcher() {
    {
      std::lock_guard<std::mutex> lock(m_);
      stop_ = true;
    }
    cv_.notify_all();
    worker_.join();
  }

  Prefetcher(const Prefetcher&) = delete;
  Prefetcher& operator=(const Prefetcher&) = delete;

  // The next item in order; nullopt after the last.
  std::optional<T> next() {
    std::unique_lock<std::mutex> lock(m_);
    if (taken_ >= count_) return std::nullopt;
    cv_.wait(lock, [this] { return !queue_.empty() || error_; });
    if (queue_.empty() && error_) std::rethrow_exception(error_);
    T item = std::move(queue_.front());
    queue_.pop_front();
    ++taken_;
    lock.unlock();
    cv_.notify_all();
    return item;
  }

 private:
  void run() {
    for (std::size_t i = 0; i < count_; ++i) {
      {
        std::unique_lock<std::mutex> lock(m_);
        cv_.wait(lock, [this] { return stop_ || queue_.size() < depth_; });
        if (stop_) return;
      }
      try {
        T item = make_(i);
        std::lock_guard<std::mutex> lock(m_);
        queue_.push_back(std::move(item));
      } catch (...) {
        std::lock_guard<std::mutex> lock(m_);
        error_ = std::current_exception();
        cv_.notify_all();
        return;
      }
      cv_.notify_all();
    }
  }

  const std::size_t count_, depth_;
  std::function<T(std::size_t)> make_;
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<T> queue_;
  std::size_t taken_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
  std::thread worker_;  // last: starts once the members above exist
};

}  // namespace gapf::pipeline
