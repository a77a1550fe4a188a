// The words for a stop's cause (session::toString(StopCause)): the head of every stop
// reason, stored in recordings and the project store and shown in the UI, so the texts of
// the six causes the safety layer latches are pinned literally here. refused and cancelled
// keep the words the session runner has always recorded for them.
#include <gtest/gtest.h>

#include <iterator>
#include <set>
#include <string>

#include "session/stop_cause.h"

namespace fes::session {
namespace {

// every cause, in declaration order (a new one makes KnowsNoCauseAfterCancelled fail)
constexpr StopCause kAllCauses[] = {
    StopCause::none,
    StopCause::emergency_stop,
    StopCause::stale_crank_data,
    StopCause::crank_stall,
    StopCause::lost_device,
    StopCause::device_fault,
    StopCause::controller_lapse,
    StopCause::refused,
    StopCause::cancelled,
};

TEST(StopCause, TheSixLatchedCausesKeepTheirStoredWords) {
  EXPECT_STREQ(toString(StopCause::emergency_stop), "emergency stop");
  EXPECT_STREQ(toString(StopCause::stale_crank_data), "stale crank data");
  EXPECT_STREQ(toString(StopCause::crank_stall), "crank stall");
  EXPECT_STREQ(toString(StopCause::lost_device), "lost device");
  EXPECT_STREQ(toString(StopCause::device_fault), "device fault");
  EXPECT_STREQ(toString(StopCause::controller_lapse), "controller lapse");
}

TEST(StopCause, RefusedAndCancelledKeepTheSessionRunnersWords) {
  EXPECT_STREQ(toString(StopCause::refused), "the stimulator refused the command");
  EXPECT_STREQ(toString(StopCause::cancelled), "cancelled");
}

TEST(StopCause, NoneHasNoTextAndEveryOtherCauseItsOwn) {
  EXPECT_STREQ(toString(StopCause::none), "");
  std::set<std::string> texts;
  for (const StopCause cause : kAllCauses) {
    if (cause == StopCause::none) continue;
    const std::string text = toString(cause);
    EXPECT_FALSE(text.empty()) << static_cast<int>(cause);
    EXPECT_TRUE(texts.insert(text).second) << "\"" << text << "\" names two causes";
  }
  EXPECT_EQ(texts.size(), std::size(kAllCauses) - 1);
}

TEST(StopCause, KnowsNoCauseAfterCancelled) {
  // the value after the last listed cause is not a cause: kAllCauses is complete
  const auto past_last = static_cast<StopCause>(static_cast<int>(StopCause::cancelled) + 1);
  EXPECT_STREQ(toString(past_last), "unknown stop cause");
  EXPECT_EQ(static_cast<int>(StopCause::cancelled) + 1, static_cast<int>(std::size(kAllCauses)));
}

}  // namespace
}  // namespace fes::session
