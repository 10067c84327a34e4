// run_stdio with an input stream tied to its output stream (as std::cin is tied to std::cout):
// the consistency worker publishes while the reading thread reads, and no two threads may ever be
// inside the output's stream buffer at once.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <sstream>
#include <streambuf>
#include <string>
#include <thread>

#include "maherp/lsp/server.hpp"

namespace maherp::lsp {
namespace {

// A stream buffer that records its bytes and whether two threads were ever inside it together.
// Every entry lingers a little so that an unsynchronised second thread is caught in the act.
class overlap_detector : public std::streambuf {
 public:
  bool overlapped() const { return overlapped_; }
  std::string text() const { return out_; }

 protected:
  int_type overflow(int_type c) override {
    guard g(*this);
    if (!traits_type::eq_int_type(c, traits_type::eof())) out_.push_back(traits_type::to_char_type(c));
    return traits_type::not_eof(c);
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    guard g(*this);
    out_.append(s, static_cast<std::size_t>(n));
    return n;
  }
  int sync() override {
    guard g(*this);
    return 0;
  }

 private:
  struct guard {
    explicit guard(overlap_detector& d) : d(d) {
      if (d.inside_.fetch_add(1) != 0) d.overlapped_ = true;
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    ~guard() { d.inside_.fetch_sub(1); }
    overlap_detector& d;
  };
  std::atomic<int> inside_{0};
  std::atomic<bool> overlapped_{false};
  std::string out_;
};

std::string frame(const std::string& body) {
  return "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
}

TEST(stdio, worker_publications_never_race_the_reader_on_a_tied_output) {
  // Every document has a composite, so each open queues a consistency pass on the worker.
  const std::string task =
      "task t {\\n  sampling 10 Hz;\\n  level 0 movement { label a, b duration exactly(0.5 s); }\\n"
      "  level 1 action { composite c { x: a; y: b; x before y; } }\\n"
      "  transitions { initial : a 1; a -> b 1; b -> end 1; }\\n}\\n";
  std::string input = frame(R"({"jsonrpc":"2.0","id":1,"method":"initialize","params":{}})");
  constexpr int documents = 60;
  for (int i = 0; i < documents; ++i)
    input += frame(R"({"jsonrpc":"2.0","method":"textDocument/didOpen","params":{"textDocument":)"
                   R"({"uri":"file:///d)" +
                   std::to_string(i) + R"(.task","version":1,"text":")" + task + "\"}}}");
  input += frame(R"({"jsonrpc":"2.0","id":2,"method":"shutdown"})");
  input += frame(R"({"jsonrpc":"2.0","method":"exit"})");

  overlap_detector sink;
  std::ostream out(&sink);
  std::istringstream in(input);
  in.tie(&out);
  EXPECT_EQ(run_stdio(in, out), 0);
  EXPECT_FALSE(sink.overlapped()) << "two threads wrote to or flushed the output at once";
  EXPECT_EQ(in.tie(), &out) << "the caller's tie is restored";
  // Each document's fast publication, whole and in order of opening.
  const std::string text = sink.text();
  std::size_t at = 0;
  for (int i = 0; i < documents; ++i) {
    at = text.find("\"uri\":\"file:///d" + std::to_string(i) + ".task\"", at);
    ASSERT_NE(at, std::string::npos) << "no publication for document " << i;
  }
}

}  // namespace
}  // namespace maherp::lsp
