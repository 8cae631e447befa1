// The front's stream (service/front_stream.h) writes an answer's head and body in one send, and
// never holds a head that no body follows. A SOCK_SEQPACKET pair keeps each send a record of its
// own, so the tests see how many sends there were, not only the bytes.
#include "service/front_stream.h"

#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <string>
#include <thread>
#include <vector>

namespace ironfit {
namespace {

class FrontStreamTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(socketpair(AF_UNIX, SOCK_SEQPACKET, 0, fds_), 0);
    const timeval most = {5, 0};  // A blocking read in a test that goes wrong ends.
    ASSERT_EQ(setsockopt(fds_[1], SOL_SOCKET, SO_RCVTIMEO, &most, sizeof(most)), 0);
    // A record must fit the send buffer whole: room for the large body's.
    const int send_bytes = 1 << 20;
    ASSERT_EQ(setsockopt(fds_[0], SOL_SOCKET, SO_SNDBUF, &send_bytes, sizeof(send_bytes)), 0);
  }
  void TearDown() override {
    close(fds_[0]);
    close(fds_[1]);
  }

  // The records the peer can read now, without waiting.
  std::vector<std::string> Records() {
    std::vector<std::string> records;
    char buffer[1 << 16];
    for (;;) {
      const ssize_t got = recv(fds_[1], buffer, sizeof(buffer), MSG_DONTWAIT);
      if (got <= 0) return records;
      records.emplace_back(buffer, static_cast<std::size_t>(got));
    }
  }

  int fds_[2] = {-1, -1};
  SocketAddresses addresses_;
};

const std::string kHead =
    "HTTP/1.1 201 Created\r\nContent-Length: 7\r\nContent-Type: application/json\r\n\r\n";

TEST_F(FrontStreamTest, AnAnswersHeadAndBodyGoInOneSend) {
  FrontStream stream(fds_[0], "", 1.0, &addresses_);
  ASSERT_EQ(stream.write(kHead.data(), kHead.size()), static_cast<ssize_t>(kHead.size()));
  EXPECT_TRUE(Records().empty()) << "the head went out before its body";
  ASSERT_EQ(stream.write("{\"a\":1}", 7), 7);
  EXPECT_EQ(Records(), std::vector<std::string>{kHead + "{\"a\":1}"});
  EXPECT_TRUE(stream.Flush());
  EXPECT_TRUE(Records().empty());
}

TEST_F(FrontStreamTest, AHeadWithoutALengthIsSentAtOnce) {
  FrontStream stream(fds_[0], "", 1.0, &addresses_);
  const std::string proceed = "HTTP/1.1 100 Continue\r\n\r\n";
  ASSERT_EQ(stream.write(proceed.data(), proceed.size()), static_cast<ssize_t>(proceed.size()));
  EXPECT_EQ(Records(), std::vector<std::string>{proceed});
  const std::string chunked = "HTTP/1.1 200 OK\r\nTransfer-Encoding: chunked\r\n\r\n";
  ASSERT_EQ(stream.write(chunked.data(), chunked.size()), static_cast<ssize_t>(chunked.size()));
  EXPECT_EQ(Records(), std::vector<std::string>{chunked});
}

TEST_F(FrontStreamTest, AHeldHeadIsSentByFlushAndBeforeARead) {
  {
    FrontStream stream(fds_[0], "", 1.0, &addresses_);  // A HEAD request's answer: no body.
    ASSERT_EQ(stream.write(kHead.data(), kHead.size()), static_cast<ssize_t>(kHead.size()));
    EXPECT_TRUE(stream.Flush());
    EXPECT_EQ(Records(), std::vector<std::string>{kHead});
  }
  FrontStream stream(fds_[0], "next", 1.0, &addresses_);
  ASSERT_EQ(stream.write(kHead.data(), kHead.size()), static_cast<ssize_t>(kHead.size()));
  char byte = 0;
  ASSERT_EQ(stream.read(&byte, 1), 1);
  EXPECT_EQ(byte, 'n');
  EXPECT_EQ(Records(), std::vector<std::string>{kHead});
}

TEST_F(FrontStreamTest, ALargeBodyGoesInASendAfterItsHead) {
  FrontStream stream(fds_[0], "", 1.0, &addresses_);
  const std::string body(80000, 'x');  // Beyond what is joined to the head (64 KiB).
  ASSERT_EQ(stream.write(kHead.data(), kHead.size()), static_cast<ssize_t>(kHead.size()));
  std::vector<std::string> records;
  std::thread reader([&] {
    std::string got;
    std::vector<char> buffer(1 << 18);  // A record longer than the buffer would be cut short.
    while (got.size() < kHead.size() + body.size()) {
      const ssize_t n = recv(fds_[1], buffer.data(), buffer.size(), 0);
      if (n <= 0) break;
      records.emplace_back(buffer.data(), static_cast<std::size_t>(n));
      got += records.back();
    }
  });
  EXPECT_EQ(stream.write(body.data(), body.size()), static_cast<ssize_t>(body.size()));
  reader.join();
  ASSERT_GE(records.size(), 2u);
  EXPECT_EQ(records[0], kHead);
}

// Only an answer's first write is held: a later one that looks like a head (a body of such
// text) is sent as it comes.
TEST_F(FrontStreamTest, OnlyTheFirstWriteIsHeld) {
  FrontStream stream(fds_[0], "", 1.0, &addresses_);
  const std::string proceed = "HTTP/1.1 100 Continue\r\n\r\n";
  ASSERT_EQ(stream.write(proceed.data(), proceed.size()), static_cast<ssize_t>(proceed.size()));
  ASSERT_EQ(stream.write(kHead.data(), kHead.size()), static_cast<ssize_t>(kHead.size()));
  EXPECT_EQ(Records(), (std::vector<std::string>{proceed, kHead}));
}

TEST_F(FrontStreamTest, IsWritableSendsAHeldHead) {
  FrontStream stream(fds_[0], "", 1.0, &addresses_);
  ASSERT_EQ(stream.write(kHead.data(), kHead.size()), static_cast<ssize_t>(kHead.size()));
  EXPECT_TRUE(stream.is_writable());  // As httplib may ask before a content provider writes.
  EXPECT_EQ(Records(), std::vector<std::string>{kHead});
}

TEST_F(FrontStreamTest, AddressesAreTheConnections) {
  addresses_.remote_ip = "192.0.2.7";
  addresses_.remote_port = 4242;
  FrontStream stream(fds_[0], "", 1.0, &addresses_);
  std::string ip;
  int port = 0;
  stream.get_remote_ip_and_port(ip, port);
  EXPECT_EQ(ip + ":" + std::to_string(port), "192.0.2.7:4242");
}

}  // namespace
}  // namespace ironfit
