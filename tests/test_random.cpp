// Known answers for the seeded generator: a change to it, which would change every seeded result
// (restarts, the parallel method's noise, batches), cannot go unnoticed. The expected values were
// computed with an independent Python transcription of SplitMix64 and xoshiro256++ (Blackman and
// Vigna); SplitMix64's first output from state 0, 0xe220a8397b1dcdaf, is the published one.
#include <gtest/gtest.h>

#include <cmath>

#include "dhik/random.hpp"

using namespace dhik;

TEST(Random, SplitMix64MatchesThePublishedFirstOutput) {
  std::uint64_t state = 0;
  EXPECT_EQ(splitmix64(state), 0xe220a8397b1dcdafull);
}

TEST(Random, XoshiroKnownAnswers) {
  Rng zero(0);
  for (const std::uint64_t want :
       {0x53175d61490b23dfull, 0x61da6f3dc380d507ull, 0x5c0fdf91ec9a7bfcull, 0x02eebf8c3bbe5e1aull})
    EXPECT_EQ(zero.next(), want);
  Rng r42(42);
  for (const std::uint64_t want :
       {0xd0764d4f4476689full, 0x519e4174576f3791ull, 0xfbe07cfb0c24ed8cull, 0xb37d9f600cd835b8ull})
    EXPECT_EQ(r42.next(), want);
}

TEST(Random, DerivedSeedsAndDrawsKnownAnswers) {
  EXPECT_EQ(derive_seed(0, 0), 0xe65c8202a38aca67ull);
  EXPECT_EQ(derive_seed(0, 1), 0xeac628632c758d58ull);
  EXPECT_EQ(derive_seed(0, 2), 0x131b7a54d371a836ull);
  EXPECT_EQ(derive_seed(7, 123456789), 0xaf1d40b9f17a4113ull);
  Rng u(42);
  EXPECT_EQ(u.uniform(), 0.8143051451229099);
  EXPECT_EQ(u.uniform(), 0.3188210400616611);
  Rng n(42);  // Box-Muller on the same two draws
  EXPECT_NEAR(n.normal(), -0.7689930538210061, 1e-15);
  EXPECT_EQ(seed_from_text("puma560"), 0x4562178402103329ull);
}
