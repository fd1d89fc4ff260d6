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
