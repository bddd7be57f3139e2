#include "g2p/data/episode.h"

#include <gtest/gtest.h>

#include <string>

#include "data_test_support.h"
#include "g2p_test_support.h"

namespace g2p::data {
namespace {

using test_support::ErrorOf;

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(EpisodeTest, LengthDurationAndName) {
  Episode e = MakeEpisode(42, 31, "left", "train");
  EXPECT_EQ(e.length(), 31);
  EXPECT_NEAR(e.duration_s(), 3.0, 1e-12);  // 30 intervals of dt = 0.1 s
  EXPECT_EQ(e.name(), "demo_42");
  e.dt = 0.2;
  EXPECT_NEAR(e.duration_s(), 6.0, 1e-12);
  EXPECT_EQ(Episode{}.length(), 0);
  EXPECT_EQ(Episode{}.duration_s(), 0.0);
  Episode one = MakeEpisode(0, 1, "left", "train");
  EXPECT_EQ(one.duration_s(), 0.0);
}

TEST(EpisodeTest, ValidateAcceptsAConsistentEpisodeWithOrWithoutPerson) {
  Episode e = MakeEpisode(3, 5, "circle", "valid");
  EXPECT_EQ(ErrorOf([&] { e.Validate(); }), "<no error>");
  e.person.clear();  // the privileged track is optional
  EXPECT_EQ(ErrorOf([&] { e.Validate(); }), "<no error>");
}

TEST(EpisodeTest, ValidateNamesTheEpisodeAndTheField) {
  const Episode good = MakeEpisode(7, 4, "left", "train");
  auto error = [&](auto edit) {
    Episode e = good;
    edit(e);
    return ErrorOf([&] { e.Validate(); });
  };
  EXPECT_TRUE(Contains(error([](Episode& e) { e.pose.clear(); }), "demo_7: no samples"));
  EXPECT_TRUE(Contains(error([](Episode& e) { e.pose.push_back(1.0); }), "not a multiple of 3"));
  EXPECT_TRUE(Contains(error([](Episode& e) { e.grid_size = 0; }), "grid_size must be > 0"));
  const std::string rgb = error([](Episode& e) { e.rgb.pop_back(); });
  EXPECT_TRUE(Contains(rgb, "demo_7: obs/rgb has 767 values, expected 768 for T = 4")) << rgb;
  EXPECT_TRUE(Contains(error([](Episode& e) { e.occupancy.push_back(0); }), "obs/occupancy"));
  EXPECT_TRUE(Contains(error([](Episode& e) { e.goal.pop_back(); }), "obs/goal"));
  EXPECT_TRUE(Contains(error([](Episode& e) { e.actions.resize(2); }), "actions has 2 values"));
  EXPECT_TRUE(Contains(error([](Episode& e) { e.person.resize(3); }), "person has 3 values"));
  EXPECT_TRUE(Contains(error([](Episode& e) { e.split = "test"; }),
                       "split must be train or valid, got 'test'"));
  EXPECT_TRUE(Contains(error([](Episode& e) { e.gesture.clear(); }), "gesture is empty"));
}

}  // namespace
}  // namespace g2p::data
