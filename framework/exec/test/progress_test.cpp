// The progress line of `rsoi run`: its text and ETA, in-place redraw on a terminal, and log
// messages that do not break it. Times are given, never measured.
#include "exec/progress.hpp"

#include <fcntl.h>
#include <pty.h>
#include <unistd.h>

#include <cstdlib>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>

namespace rsoi::framework {
namespace {

TEST(ProgressText, GivesShareDoneSpeedAndTheWallTimeLeft) {
  // 18 s of sim time in 3 s of wall time: 6x, so the remaining 162 s take 27 s.
  EXPECT_EQ(ProgressText(FromSeconds(18.0), FromSeconds(180.0), 3.0),
            "t = 18.00 / 180.00 s (10 %, 6.0x real time, ETA 27 s)");
  EXPECT_EQ(ProgressText(FromSeconds(10.0), FromSeconds(180.0), 10.0),
            "t = 10.00 / 180.00 s (6 %, 1.0x real time, ETA 2 min 50 s)");
}

TEST(ProgressText, AtTheEndGivesTheWallTimeTakenInsteadOfAnEta) {
  EXPECT_EQ(ProgressText(FromSeconds(180.0), FromSeconds(180.0), 31.2),
            "t = 180.00 / 180.00 s (100 %, 5.8x real time, 32 s)");
}

TEST(ProgressText, WithoutAnEndGivesTheTimeOnly) { EXPECT_EQ(ProgressText(FromSeconds(4.5), 0, 2.0), "t = 4.50 s"); }

TEST(EtaText, RoundsUpToWholeSecondsMinutesAndHours) {
  EXPECT_EQ(EtaText(0.0), "0 s");
  EXPECT_EQ(EtaText(0.2), "1 s");
  EXPECT_EQ(EtaText(59.0), "59 s");
  EXPECT_EQ(EtaText(60.0), "1 min 00 s");
  EXPECT_EQ(EtaText(125.0), "2 min 05 s");
  EXPECT_EQ(EtaText(3720.0), "1 h 02 min");
  EXPECT_EQ(EtaText(-3.0), "0 s");
}

TEST(ProgressLine, RedrawsOneLineInPlaceAndEndsItOnFinish) {
  std::ostringstream term;
  ProgressLine line(term);
  EXPECT_FALSE(line.shown());
  line.Show("t = 1");
  line.Show("t = 2");
  EXPECT_TRUE(line.shown());
  line.Finish();
  EXPECT_FALSE(line.shown());
  EXPECT_EQ(term.str(), "\rt = 1\x1b[K\rt = 2\x1b[K\n");
  line.Finish();  // nothing shown: nothing written
  EXPECT_EQ(term.str(), "\rt = 1\x1b[K\rt = 2\x1b[K\n");
}

TEST(ProgressLine, OtherOutputClearsTheLineAndRedrawsItBelow) {
  std::ostringstream term;
  ProgressLine line(term);
  line.Interrupt([&] { term << "before any progress\n"; });
  line.Show("t = 1");
  line.Interrupt([&] { term << "a message\n"; });
  EXPECT_EQ(term.str(), "before any progress\n\rt = 1\x1b[K\r\x1b[Ka message\n\rt = 1\x1b[K");
}

TEST(ProgressAwareSink, LogMessagesGoAboveTheProgressLineWithTheLoggersPattern) {
  std::ostringstream term;
  ProgressLine line(term);
  auto sink = std::make_shared<ProgressAwareSink>(std::make_shared<spdlog::sinks::ostream_sink_mt>(term), line);
  spdlog::logger logger("progress_test", sink);
  logger.set_pattern("[%l] %v");
  line.Show("t = 1");
  logger.warn("instance 'x' went to error");
  EXPECT_EQ(term.str(), "\rt = 1\x1b[K\r\x1b[K[warning] instance 'x' went to error\n\rt = 1\x1b[K");
}

TEST(ShouldRedrawInPlace, OnATerminalOnlyAndNotWhenTermIsDumb) {
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  EXPECT_FALSE(ShouldRedrawInPlace(fds[1]));
  close(fds[0]);
  close(fds[1]);

  int master = -1;
  int slave = -1;
  ASSERT_EQ(openpty(&master, &slave, nullptr, nullptr, nullptr), 0);
  const char* old = std::getenv("TERM");
  const std::string saved = old != nullptr ? old : "";
  setenv("TERM", "xterm", 1);
  EXPECT_TRUE(ShouldRedrawInPlace(slave));
  setenv("TERM", "dumb", 1);
  EXPECT_FALSE(ShouldRedrawInPlace(slave));
  if (old != nullptr) {
    setenv("TERM", saved.c_str(), 1);
  } else {
    unsetenv("TERM");
  }
  close(master);
  close(slave);
}

}  // namespace
}  // namespace rsoi::framework
