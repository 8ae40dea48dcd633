// SPDX-License-Identifier: GPL-3.0-or-later
// The study runner's lines go to the sink its caller installed (engine/report.hpp), and nowhere
// without one: the runner never prints by itself.
#include "engine/report.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

using namespace demcal;

TEST(Report, LinesGoToTheInstalledSinkByChannelAndNowhereWithoutOne) {
  std::vector<std::string> progress, errors;
  report::printf("before any sink %d\n", 1);  // dropped
  {
    const report::ScopedSink outer([&](report::Channel c, std::string_view t) {
      (c == report::Channel::Error ? errors : progress).emplace_back(t);
    });
    report::printf("stage %s: %d of %d\n", "settle", 3, 12);
    report::eprintf("demcal: every one of the %d evaluations failed\n", 4);
    std::vector<std::string> inner_lines;
    {
      const report::ScopedSink inner([&](report::Channel, std::string_view t) { inner_lines.emplace_back(t); });
      report::printf("inner\n");
    }
    EXPECT_EQ(inner_lines, std::vector<std::string>{"inner\n"});
    report::printf("%s\n", std::string(5000, 'x').c_str());  // longer than any fixed buffer
  }
  report::printf("after the scope\n");  // dropped again
  ASSERT_EQ(progress.size(), 2u);
  EXPECT_EQ(progress[0], "stage settle: 3 of 12\n");
  EXPECT_EQ(progress[1].size(), 5001u);
  EXPECT_EQ(errors, std::vector<std::string>{"demcal: every one of the 4 evaluations failed\n"});
}

TEST(Report, ANarrowerSinkPassesItsErrorsOnToTheOneItReplaced) {
  // the campaign's summaries (engine/campaign.cpp) hide the progress of the studies they read
  // back but pass their errors on to the caller's sink, not to the terminal behind its back
  std::vector<std::string> seen;
  const report::ScopedSink caller([&](report::Channel, std::string_view t) { seen.emplace_back(t); });
  {
    const report::Sink outer = report::installed();
    const report::ScopedSink quiet([outer](report::Channel c, std::string_view t) {
      if (c == report::Channel::Error && outer) outer(c, t);
    });
    report::printf("progress\n");
    report::eprintf("error\n");
  }
  EXPECT_EQ(seen, std::vector<std::string>{"error\n"});
  const report::ScopedSink none(report::Sink{});
  EXPECT_FALSE(report::installed());
}
