#include "aggregator/belief_client.h"

#include <gtest/gtest.h>
#include <zmq.hpp>

#include "core/wire/wire.h"

namespace birdseye::aggregator {
namespace {

TEST(BeliefClient, SenderDeliversADecodableBelief) {
  zmq::context_t ctx(1);
  zmq::socket_t pull(ctx, zmq::socket_type::pull);
  pull.bind("tcp://127.0.0.1:27901");
  BeliefSender sender("tcp://127.0.0.1:27901");
  messages::Belief b;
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

namespace birdseye::aggregator {
namespace {

TEST(BeliefClient, OptionsNameWhatIsMissingOrOutOfRange) {
  BeliefSendOptions o;
  std::string why;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_EQ(why.rfind("--robot", 0), 0u) << why;
  o.robot = "r1";
  EXPECT_FALSE(o.Check(&why));
  EXPECT_EQ(why.rfind("--trajectory", 0), 0u) << why;
  o.trajectory = "belief.tum";
  EXPECT_TRUE(o.Check(&why)) << why;
  o.speed = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_EQ(why.rfind("--speed", 0), 0u) << why;
  o.speed = 1;
  o.queue_limit = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_EQ(why.rfind("--queue-limit", 0), 0u) << why;
  o.queue_limit = 10;
  o.endpoint = "";
  EXPECT_FALSE(o.Check(&why));
  EXPECT_EQ(why.rfind("--aggregator", 0), 0u) << why;
}

}  // namespace
}  // namespace birdseye::aggregator
