#include "sacrwb/sim/idm.h"

#include <gtest/gtest.h>

namespace sacrwb::sim {
namespace {

const IdmParams kPaper{3.0, 1.5, 5.0, 10.0, 10.0};

TEST(Idm, FreeRoad) {
  EXPECT_DOUBLE_EQ(idm_free(kPaper, 0.0), 3.0);
  EXPECT_DOUBLE_EQ(idm_free(kPaper, 10.0), 0.0);
  // 3 (1 - 0.5^4) = 2.8125
  EXPECT_DOUBLE_EQ(idm_accel(kPaper, 5.0, kNoLeaderGap_m, 0.0), 2.8125);
}

TEST(Idm, FollowingAtEqualSpeed) {
  // s* = 10 + 5*1.5 = 17.5; a = 3 (1 - 0.0625 - (17.5/20)^2) = 0.515625
  EXPECT_NEAR(idm_accel(kPaper, 5.0, 20.0, 5.0), 0.515625, 1e-12);
}

TEST(Idm, ApproachingStandingObstacle) {
  // s* = 10 + 15 + 10*10 / (2 sqrt(15)) = 37.90994; a = 3 (1 - 1 - (37.90994/30)^2) = -4.79061
  EXPECT_NEAR(idm_accel(kPaper, 10.0, 30.0, 0.0), -4.79061, 1e-4);
}

TEST(Idm, StandstillAtJamDistanceIsEquilibrium) {
  EXPECT_NEAR(idm_accel(kPaper, 0.0, 10.0, 0.0), 0.0, 1e-12);
  // Custom jam gap (the stop line uses 0.5 m).
  EXPECT_NEAR(idm_accel(kPaper, 0.0, 0.5, 0.0, 0.5), 0.0, 1e-12);
  EXPECT_LT(idm_accel(kPaper, 0.0, 5.0, 0.0), 0.0);
}

TEST(Idm, FasterLeaderDoesNotBrakeHarder) {
  EXPECT_GT(idm_accel(kPaper, 8.0, 25.0, 10.0), idm_accel(kPaper, 8.0, 25.0, 4.0));
}

}  // namespace
}  // namespace sacrwb::sim
