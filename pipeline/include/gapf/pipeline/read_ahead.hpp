#pragma once
// Reading a sequence's frames ahead (`gapf run`, RunConfig::read_ahead): one reader thread passes
// over and decodes the next frames while the caller detects the current one, so that the video
// decode and the image files' reading overlap the forward pass instead of adding to it.
//
// Which frames are decoded depends on the keyframe rule, and under `auto` on which earlier frames
// were used (keyframes.hpp): the reader plans with the caller's keyframe state. It decodes a
// frame, then waits for that frame's outcome as the caller will have it if the frame is used
// (assume(), given before the forward pass), and goes on from there. A frame that turns out
// unused after all (its detection failed) can leave the reader's plan wrong for the frames after
// it: each frame is checked when taken, and at the first one the reader handled otherwise than
// the caller wants, the reader is stopped, the source rewound to that frame and the reader
// restarted with the caller's state. So take() gives, frame for frame, what the source's pass()
// and decode() called in the caller's order would give, failures and the end included.
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>

namespace gapf::pipeline {

// The frames of a sequence, read strictly in order: one pass() or decode() per frame index
// 0, 1, 2, ... (a video cannot go back), or rewind() first.
template <class Pixels>
class SequentialFrames {
 public:
  virtual ~SequentialFrames() = default;
  virtual bool has(int i) const = 0;  // frame i may exist (false past a known end)
  // Past frame i without its pixels (a video's grab). False at the end.
  virtual bool pass(int i) = 0;
  // Frame i's pixels. False at the end; an unreadable frame gives empty pixels and `why`.
  virtual bool decode(int i, Pixels& px, std::string& why) = 0;
  // Positions the source so that its next call is for frame i (i <= the frames called so far).
  virtual void rewind(int i) = 0;
};

template <class Pixels, class State>
class ReadAhead {
 public:
  // Does the caller want frame i decoded, in this keyframe state?
  using Wanted = std::function<bool(int, const State&)>;
  struct Frame {
    bool more = false;  // false: the source ended at this frame
    Pixels pixels{};
    std::string why;  // an unreadable frame's reason
  };

  // depth: decoded frames held ready beyond the one the caller holds (0: no thread, each frame
  // read when taken). Passed frames (no pixels) are not counted, up to kMaxPassedAhead.
  // by_outcome: whether `wanted` depends on the state (false: on the frame index alone; the
  // reader then never waits for an outcome).
  ReadAhead(SequentialFrames<Pixels>& source, std::size_t depth, Wanted wanted, const State& start, bool by_outcome)
      : source_(source), depth_(depth), wanted_(std::move(wanted)), by_outcome_(by_outcome) {
    if (depth_ > 0) startAt(0, start);
  }
  ~ReadAhead() { stopReader(); }
  ReadAhead(const ReadAhead&) = delete;
  ReadAhead& operator=(const ReadAhead&) = delete;

  // Frame i, decoded or passed over as the caller asks. `now`: the caller's state after frame
  // i - 1. Frames are taken in order, each once. Rethrows the source's exception at its frame.
  Frame take(int i, bool decode, const State& now) {
    if (depth_ == 0) return readNow(i, decode);
    std::unique_lock<std::mutex> lock(m_);
    if (i != expected_) throw std::logic_error("ReadAhead: frames taken out of order");
    if (by_outcome_ && waiting_for_ >= 0 && waiting_for_ < i && known_ < waiting_for_) {
      publish(i - 1, now);  // the frame the reader waits on was not used: the state as it is
      cv_.notify_all();
    }
    cv_.wait(lock, [this] { return !queue_.empty() || done_; });
    if (queue_.empty() || queue_.front().index != i || queue_.front().decoded != decode) {
      // The reader planned this frame otherwise (or stopped before it): restart it here.
      lock.unlock();
      ++restarts_;
      stopReader();
      source_.rewind(i);
      startAt(i, now);
      lock.lock();
      cv_.wait(lock, [this] { return !queue_.empty() || done_; });
      if (queue_.empty() || queue_.front().index != i || queue_.front().decoded != decode)
        throw std::logic_error("ReadAhead: the restarted reader did not plan frame " + std::to_string(i) + " as asked");
    }
    Item item = std::move(queue_.front());
    queue_.pop_front();
    expected_ = i + 1;
    if (item.decoded) --decoded_queued_;
    lock.unlock();
    cv_.notify_all();
    if (item.error) std::rethrow_exception(item.error);
    return std::move(item.frame);
  }

  // The caller's state after frame i (just taken, decoded) if the frame is used: the reader plans
  // the frames after it with this while the caller works on frame i.
  void assume(int i, const State& if_used) {
    if (depth_ == 0 || !by_outcome_) return;
    {
      std::lock_guard<std::mutex> lock(m_);
      if (known_ < i) publish(i, if_used);
    }
    cv_.notify_all();
  }

  // Whether assume() is of use (a thread that plans by outcome): lets the caller skip building it.
  bool wantsAssumptions() const { return depth_ > 0 && by_outcome_; }
  int restarts() const { return restarts_; }  // rewinds after a wrong plan (tests, diagnostics)

  // Passed-over frames queued beyond the decoded ones (a bound on the queue's length).
  static constexpr std::size_t kMaxPassedAhead = 4096;

 private:
  struct Item {
    int index = 0;
    bool decoded = false;
    Frame frame;
    std::exception_ptr error;
  };

  Frame readNow(int i, bool decode) {
    Frame f;
    f.more = decode ? source_.decode(i, f.pixels, f.why) : source_.pass(i);
    return f;
  }

  void publish(int after, const State& s) {  // under m_
    plan_ = s;
    known_ = after;
  }

  void startAt(int i, const State& s) {
    queue_.clear();
    decoded_queued_ = 0;
    stop_ = done_ = false;
    waiting_for_ = -1;
    plan_ = s;
    known_ = i - 1;
    expected_ = i;
    reader_ = std::thread([this, i] { run(i); });
  }

  void stopReader() {
    if (!reader_.joinable()) return;
    {
      std::lock_guard<std::mutex> lock(m_);
      stop_ = true;
    }
    cv_.notify_all();
    reader_.join();
  }

  void run(int first) {
    std::optional<State> state;
    {
      std::lock_guard<std::mutex> lock(m_);
      state.emplace(*plan_);
    }
    for (int i = first;; ++i) {
      Item item;
      item.index = i;
      try {
        if (!source_.has(i)) break;  // the caller stops here too
        item.decoded = wanted_(i, *state);
      } catch (...) {
        item.error = std::current_exception();
      }
      {
        std::unique_lock<std::mutex> lock(m_);
        cv_.wait(lock, [&] {
          return stop_ || (item.decoded ? decoded_queued_ < depth_ : queue_.size() - decoded_queued_ < kMaxPassedAhead);
        });
        if (stop_) return;
      }
      if (!item.error) {
        try {
          item.frame.more = item.decoded ? source_.decode(i, item.frame.pixels, item.frame.why) : source_.pass(i);
        } catch (...) {
          item.error = std::current_exception();
        }
      }
      const bool last = item.error || !item.frame.more;
      const bool wait = item.decoded && by_outcome_ && !last;
      {
        std::unique_lock<std::mutex> lock(m_);
        if (item.decoded) ++decoded_queued_;
        queue_.push_back(std::move(item));
        if (wait) waiting_for_ = i;
      }
      cv_.notify_all();
      if (last) break;
      if (wait) {
        std::unique_lock<std::mutex> lock(m_);
        cv_.wait(lock, [&] { return stop_ || known_ >= i; });
        if (stop_) return;
        waiting_for_ = -1;
        state.emplace(*plan_);
      }
    }
    {
      std::lock_guard<std::mutex> lock(m_);
      done_ = true;
    }
    cv_.notify_all();
  }

  SequentialFrames<Pixels>& source_;
  const std::size_t depth_;
  const Wanted wanted_;
  const bool by_outcome_;
  int restarts_ = 0;  // the caller's thread only

  std::mutex m_;
  std::condition_variable cv_;
  std::deque<Item> queue_;
  std::size_t decoded_queued_ = 0;
  bool stop_ = false, done_ = false;
  int expected_ = 0;      // the next frame the caller takes
  int waiting_for_ = -1;  // the decoded frame whose outcome the reader waits for
  std::optional<State> plan_;  // the caller's state after frame known_
  int known_ = -1;
  std::thread reader_;
};

}  // namespace gapf::pipeline
