/// The metrics' Prometheus text: counters move, the histogram is cumulative.

#include <string>

#include <gtest/gtest.h>

#include "server/metrics.hpp"

namespace pageturn::server {
namespace {

bool has(const std::string& text, const std::string& line) {
  return text.find(line + "\n") != std::string::npos;
}

TEST(Metrics, CountersAndErrorsByCode) {
  Metrics m;
  m.session_opened();
  m.session_opened();
  m.session_closed();
  m.frame_sent(100);
  m.frame_sent(50);
  m.grab_received();
  m.grab_stale();
  m.error("bad_json");
  m.error("bad_json");
  const std::string t = m.prometheus();
  EXPECT_TRUE(has(t, "pageturn_sessions 1")) << t;
  EXPECT_TRUE(has(t, "pageturn_sessions_opened_total 2"));
  EXPECT_TRUE(has(t, "pageturn_frames_sent_total 2"));
  EXPECT_TRUE(has(t, "pageturn_bytes_sent_total{kind=\"geometry\"} 150"));
  EXPECT_TRUE(has(t, "pageturn_grabs_stale_total 1"));
  EXPECT_TRUE(has(t, "pageturn_errors_total{code=\"bad_json\"} 2"));
  EXPECT_TRUE(has(t, "pageturn_errors_total{code=\"not_cached\"} 0"));  // listed from the start
  EXPECT_EQ(m.errors("bad_json"), 2u);
}

TEST(Metrics, PoseHistogramIsCumulativePerModel) {
  Metrics m;
  const int cone = Metrics::model_index("cone");
  ASSERT_GE(cone, 0);
  EXPECT_EQ(Metrics::model_index("no-such-model"), -1);
  m.pose_time(cone, 3e-6);  // in le=5e-06 and above
  m.pose_time(cone, 2e-3);  // in le=0.0025 and above
  m.pose_time(cone, 20.0);  // only in +Inf
  m.pose_time(Metrics::model_index("peel2d"), 1e-7);
  m.pose_time(-1, 1.0);  // ignored
  m.pose_time(99, 1.0);  // ignored
  const std::string t = m.prometheus();
  EXPECT_TRUE(has(t, "pageturn_pose_seconds_bucket{model=\"cone\",le=\"2.5e-06\"} 0")) << t;
  EXPECT_TRUE(has(t, "pageturn_pose_seconds_bucket{model=\"cone\",le=\"5e-06\"} 1"));
  EXPECT_TRUE(has(t, "pageturn_pose_seconds_bucket{model=\"cone\",le=\"0.001\"} 1"));
  EXPECT_TRUE(has(t, "pageturn_pose_seconds_bucket{model=\"cone\",le=\"0.0025\"} 2"));
  EXPECT_TRUE(has(t, "pageturn_pose_seconds_bucket{model=\"cone\",le=\"10\"} 2")) << t;
  EXPECT_TRUE(has(t, "pageturn_pose_seconds_bucket{model=\"cone\",le=\"+Inf\"} 3"));
  EXPECT_TRUE(has(t, "pageturn_pose_seconds_count{model=\"cone\"} 3"));
  EXPECT_TRUE(has(t, "pageturn_pose_seconds_count{model=\"peel2d\"} 1"));
  EXPECT_TRUE(has(t, "pageturn_pose_seconds_count{model=\"fem-shell\"} 0"));
  EXPECT_EQ(t.find("no-such-model"), std::string::npos);
}

}  // namespace
}  // namespace pageturn::server
