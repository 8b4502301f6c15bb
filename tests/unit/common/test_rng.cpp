// Counter-based RNG (common/include/rdv/common/rng.hpp).

#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "rdv/common/rng.hpp"

namespace rdv::common {
namespace {

TEST(CounterRng, Mix64IsSplitMix64) {
  // The first output of SplitMix64 seeded with 0 (reference implementation by S. Vigna).
  static_assert(mix64(0) == 0xE220A8397B1DCDAFULL);
  EXPECT_EQ(mix64(0), 0xE220A8397B1DCDAFULL);
}

TEST(CounterRng, DrawsArePureFunctionsOfSeedStreamAndCounter) {
  CounterRng a(1, 2, 3);
  CounterRng b(1, 2, 3);
  for (int i = 0; i < 100; ++i) {
    EXPECT_EQ(a.counter(), static_cast<std::uint64_t>(i));
    EXPECT_EQ(a.next_u64(), b.next_u64());
  }
  std::set<std::uint64_t> firsts;
  for (std::uint64_t s = 0; s < 10; ++s)
    for (std::uint64_t t = 0; t < 10; ++t)
      for (std::uint64_t l = 0; l < 10; ++l) firsts.insert(CounterRng(s, t, l).next_u64());
  EXPECT_EQ(firsts.size(), 1000u);  // no two of the 1000 streams start alike
  // Swapping trial and leg gives a different stream.
  EXPECT_NE(CounterRng(5, 1, 2).next_u64(), CounterRng(5, 2, 1).next_u64());
}

TEST(CounterRng, UniformIsInTheOpenUnitIntervalWithTheRightMean) {
  CounterRng r(42, 0, 0);
  constexpr int kN = 200000;
  double sum = 0.0;
  for (int i = 0; i < kN; ++i) {
    const double u = r.uniform();
    ASSERT_GT(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
  }
  EXPECT_NEAR(sum / kN, 0.5, 5.0 * std::sqrt(1.0 / 12.0 / kN));
}

}  // namespace
}  // namespace rdv::common
