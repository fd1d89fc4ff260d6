#include "core/messages/belief_files.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "core/util/config_error.h"

namespace birdseye::messages {
namespace {

std::string Write(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p.string();
}

TEST(BeliefFiles, ObservationsJoinTheNearestPoseOrStandAlone) {
  const std::vector<geometry::Pose2> poses = {{1.0, 0, 0, 0}, {1.1, 0.1, 0, 0}, {1.2, 0.2, 0, 0}};
  const auto obs = LoadObservations(Write("be_obs.csv", "t,label,x,y\n1.12,ball,3,4\n1.1,r2,1,1\n5.0,ball,0,0\n5.0,r3,1,0\n"));
  ASSERT_EQ(obs.size(), 4u);
  const auto b = BeliefsFromFiles("r1", poses, obs);
  ASSERT_EQ(b.size(), 4u);  // three poses + one object-only belief at 5 s holding two objects
  EXPECT_TRUE(b[1].has_pose);
  ASSERT_EQ(b[1].objects.size(), 2u);
  EXPECT_EQ(b[1].objects[0].label, "r2");  // sorted by time: 1.1 before 1.12
  EXPECT_EQ(b[1].objects[1].label, "ball");
  EXPECT_EQ(b[1].objects[1].x, 3);
  EXPECT_FALSE(b[3].has_pose);
  EXPECT_EQ(b[3].t_ns, 5'000'000'000);
  EXPECT_EQ(b[3].objects.size(), 2u);
}

TEST(BeliefFiles, MalformedObservationRowIsNamed) {
  const auto path = Write("be_bad.csv", "0.1,ball,1,2\n0.2,ball,x,2\n");
  try {
    LoadObservations(path);
    FAIL();
  } catch (const util::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("line 2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("t,label,x,y"), std::string::npos);
  }
}

}  // namespace
}  // namespace birdseye::messages
