#include "core/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <cmath>
#include <vector>

namespace torsomorph {
namespace {

// Every chunk is computed once and before its emit; the emits come one at a time in chunk
// order whatever the number of threads, so an order-dependent floating-point sum has the
// same bits on one thread and on many.
TEST(OrderedChunks, EmitsInChunkOrderAfterTheirComputeAndGiveTheSameBitsOnAnyThreadCount) {
  const int chunks = 200, buffers = 3, per_chunk = 50;
  auto run = [&](int threads) {
    std::vector<std::vector<double>> store(buffers, std::vector<double>(per_chunk));
    std::vector<std::atomic<int>> computed(chunks);
    std::vector<int> order;
    std::atomic<int> emitting{0};
    bool overlapping_emits = false, emit_before_compute = false;
    double sum = 0.0;
    ordered_chunks(
        chunks, buffers, threads,
        [&](int c, int b) {
          ASSERT_EQ(b, c % buffers);
          for (int i = 0; i < per_chunk; ++i) store[b][i] = std::sin(1e-3 * (c * per_chunk + i)) * 1e3 + 1e-7 * i;
          computed[c]++;
        },
        [&](int c, int b) {
          if (emitting.fetch_add(1) != 0) overlapping_emits = true;
          if (computed[c].load() != 1) emit_before_compute = true;
          for (int i = 0; i < per_chunk; ++i) sum += store[b][i];
          order.push_back(c);
          emitting.fetch_sub(1);
        });
    EXPECT_FALSE(overlapping_emits);
    EXPECT_FALSE(emit_before_compute);
    EXPECT_EQ(order.size(), static_cast<size_t>(chunks));
    for (size_t c = 0; c < order.size(); ++c) EXPECT_EQ(order[c], static_cast<int>(c));
    return sum;
  };
  const double one = run(1), two = run(2), many = run(8);
  EXPECT_NE(one, 0.0);
  EXPECT_EQ(one, two);
  EXPECT_EQ(one, many);
  ordered_chunks(0, buffers, 2, [](int, int) { FAIL(); }, [](int, int) { FAIL(); });
}

// Both functions run, each once, and side by side when a thread is free (each waits for the
// other to have started, with a time limit so that a one-core machine still passes);
// an exception of either reaches the caller.
TEST(SideBySide, RunsBothAndRethrowsAnException) {
  std::atomic<int> a{0}, b{0};
  std::atomic<bool> a_saw_b{false}, b_saw_a{false};
  auto wait_for = [](const std::atomic<int>& other) {
    for (int i = 0; i < 2000 && other.load() == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    return other.load() != 0;
  };
  side_by_side([&] { ++a; a_saw_b = wait_for(b); }, [&] { ++b; b_saw_a = wait_for(a); });
  EXPECT_EQ(a.load(), 1);
  EXPECT_EQ(b.load(), 1);
  if (job_count(0) >= 2) {
    EXPECT_TRUE(a_saw_b.load() && b_saw_a.load()) << "not side by side on a machine of 2 or more cores";
  }
  EXPECT_THROW(side_by_side([] {}, [] { throw std::runtime_error("b"); }), std::runtime_error);
  EXPECT_THROW(side_by_side([] { throw std::invalid_argument("a"); }, [] {}), std::invalid_argument);
}

}  // namespace
}  // namespace torsomorph
