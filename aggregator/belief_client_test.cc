#include "aggregator/belief_client.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <zmq.hpp>

#include "core/util/error.h"
#include "core/wire/wire.h"

namespace birdseye::aggregator {
namespace {

std::string Write(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p.string();
}

TEST(BeliefClient, ObservationsJoinTheNearestPoseOrStandAlone) {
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

TEST(BeliefClient, MalformedObservationRowIsNamed) {
  const auto path = Write("be_bad.csv", "0.1,ball,1,2\n0.2,ball,x,2\n");
  try {
    LoadObservations(path);
    FAIL();
  } catch (const util::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("line 2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("t,label,x,y"), std::string::npos);
  }
}

TEST(BeliefClient, SenderDeliversADecodableBelief) {
  zmq::context_t ctx(1);
  zmq::socket_t pull(ctx, zmq::socket_type::pull);
  pull.bind("tcp://127.0.0.1:27901");
  BeliefSender sender("tcp://127.0.0.1:27901");
  world::Belief b;
  b.robot = "r7";
  b.has_pose = true;
  b.x = 1.5;
  b.objects = {{"ball", 2, 3}};
  ASSERT_TRUE(sender.Send(b, true));
  pull.set(zmq::sockopt::rcvtimeo, 3000);
  zmq::message_t topic, body;
  ASSERT_TRUE(pull.recv(topic));
  ASSERT_TRUE(topic.more());
  ASSERT_TRUE(pull.recv(body));
  EXPECT_EQ(topic.to_string(), wire::kTopicBelief);
  std::string why;
  const auto d = wire::DecodeBelief(body.to_string(), &why);
  ASSERT_TRUE(d) << why;
  EXPECT_EQ(d->robot, "r7");
  EXPECT_EQ(d->x, 1.5);
  EXPECT_EQ(d->objects.at(0).label, "ball");
  sender.Flush(100);
  EXPECT_FALSE(sender.Send(b));
  EXPECT_EQ(sender.dropped(), 1u);
}

}  // namespace
}  // namespace birdseye::aggregator
