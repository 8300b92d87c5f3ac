// Reading ahead (prefetch.hpp): items come out in order, the producer stays within its bound, an
// error surfaces at its item, and an early stop joins the producer.
#include "gapf/pipeline/prefetch.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <string>

using gapf::pipeline::Prefetcher;

TEST(Prefetcher, GivesEveryItemInOrderWithinTheBound) {
  std::atomic<int> made{0}, taken{0}, worst{0};
  Prefetcher<std::string> p(50, [&](std::size_t i) {
    const int ahead = made.fetch_add(1) + 1 - taken.load();
    worst = std::max(worst.load(), ahead);
    return "frame " + std::to_string(i);
  }, 2);
  for (int i = 0; i < 50; ++i) {
    auto v = p.next();
    ASSERT_TRUE(v.has_value());
    EXPECT_EQ(*v, "frame " + std::to_string(i));
    ++taken;
  }
  EXPECT_FALSE(p.next().has_value());
  EXPECT_EQ(made.load(), 50);
  // At most depth queued, one being made, and one the consumer holds but has not counted yet.
  EXPECT_LE(worst.load(), 4);
}

TEST(Prefetcher, RethrowsTheProducersErrorAtItsItem) {
  Prefetcher<int> p(5, [](std::size_t i) -> int {
    if (i == 3) throw std::runtime_error("cannot read 3");
    return static_cast<int>(i);
  });
  for (int i = 0; i < 3; ++i) EXPECT_EQ(*p.next(), i);
  EXPECT_THROW(p.next(), std::runtime_error);
}

TEST(Prefetcher, StopsWhenDestroyedEarly) {
  std::atomic<int> made{0};
  {
    Prefetcher<int> p(1000000, [&](std::size_t i) {
      ++made;
      return static_cast<int>(i);
    }, 2);
    EXPECT_EQ(*p.next(), 0);
  }
  EXPECT_LT(made.load(), 10);
  Prefetcher<int> empty(0, [](std::size_t) { return 0; });
  EXPECT_FALSE(empty.next().has_value());
}
