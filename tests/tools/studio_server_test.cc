// The studio's HTTP layer, in-process on a free port: routes, security checks, a few thousand random
// requests (all answered 2xx/4xx, no crash), and the ops log of a session driven over HTTP replaying
// to the same label map.
#include "tools/studio/studio_server.h"

#include <arpa/inet.h>
#include <httplib.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <filesystem>
#include <functional>
#include <mutex>
#include <random>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "voxel/segmentation/seg_script.h"
#include "voxel/segmentation/seg_session.h"

namespace jointsynth::studio {
namespace {

ScalarImage SmallImage() {
  ScalarImage image;
  image.geometry.dims = {24, 20, 10};
  image.geometry.spacing_mm = {0.6, 0.6, 1.0};
  image.data.resize(image.geometry.size());
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 5.0);
  for (int k = 0; k < 10; ++k)
    for (int j = 0; j < 20; ++j)
      for (int i = 0; i < 24; ++i) image.at(i, j, k) = static_cast<float>((i < 12 ? 100 : 300) + noise(rng));
  return image;
}

LabelImage Empty(const ScalarImage& image) {
  LabelImage l;
  l.geometry = image.geometry;
  l.data.assign(image.data.size(), 0);
  return l;
}

class StudioServerTest : public ::testing::Test {
 protected:
  void Start(const std::string& ops_log = "", std::function<void()> before_render = {}) {
    session_ = std::make_unique<SegSession>(SmallImage(), Empty(SmallImage()), DefaultStructures());
    if (!ops_log.empty()) {
      ASSERT_TRUE(session_->OpenOpsLog(ops_log, true).ok());
    }
    StudioOptions options{0, Dir() + "/saved.seg.nrrd"};
    options.before_render = std::move(before_render);
    server_ = std::make_unique<StudioServer>(*session_, std::move(options));
    Expected<int> port = server_->Bind();
    ASSERT_TRUE(port.ok());
    port_ = *port;
    thread_ = std::thread([this] { server_->Run(); });
    client_ = std::make_unique<httplib::Client>("127.0.0.1", port_);
    client_->set_connection_timeout(5);
    client_->set_read_timeout(10);
  }
  void TearDown() override {
    if (server_) server_->Stop();
    if (thread_.joinable()) thread_.join();
  }
  static std::string Dir() {
    const std::string dir = (std::filesystem::path(JOINTSYNTH_BINARY_DIR) / "test_out" / "studio_server").string();
    std::filesystem::create_directories(dir);
    return dir;
  }
  int Post(const std::string& path, const std::string& body, const char* type = "application/json") {
    auto res = client_->Post(path.c_str(), body, type);
    return res ? res->status : -1;
  }
  int Get(const std::string& path) {
    auto res = client_->Get(path.c_str());
    return res ? res->status : -1;
  }

  std::unique_ptr<SegSession> session_;
  std::unique_ptr<StudioServer> server_;
  std::thread thread_;
  std::unique_ptr<httplib::Client> client_;
  int port_ = 0;
};

TEST_F(StudioServerTest, ServesThePageAndTheApi) {
  Start();
  auto page = client_->Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("jointsynth studio"), std::string::npos);
  EXPECT_EQ(Get("/studio.js"), 200);
  EXPECT_EQ(Get("/studio.css"), 200);
  auto info = client_->Get("/api/info");
  ASSERT_TRUE(info);
  EXPECT_EQ(info->status, 200);
  const auto j = nlohmann::json::parse(info->body);
  EXPECT_EQ(j["dims"][0], 24);
  EXPECT_EQ(j["planes"]["sagittal"]["size"][0], 20);
  auto slice = client_->Get("/api/slice?plane=axial&index=3&width=64");
  ASSERT_TRUE(slice);
  EXPECT_EQ(slice->status, 200);
  EXPECT_EQ(slice->get_header_value("Content-Type"), "image/png");
  EXPECT_EQ(slice->body.substr(1, 3), "PNG");

  auto op = client_->Post("/api/op", R"({"tool":"grow_threshold","plane":"axial","structure":2,"view":"axial","slice":4,"u":3,"v":3,"lower":50,"upper":150})",
                          "application/json");
  ASSERT_TRUE(op);
  ASSERT_EQ(op->status, 200) << op->body;
  EXPECT_EQ(nlohmann::json::parse(op->body)["changed_voxels"], 12 * 20);  // the left half of slice 4
  EXPECT_EQ(Post("/api/undo", "{}"), 200);
  EXPECT_EQ(Post("/api/redo", "{}"), 200);
  EXPECT_EQ(Post("/api/structure", R"({"label":2,"color":[0,1,0],"alpha":0.7})"), 200);
  EXPECT_EQ(Post("/api/display", R"({"colormap":{"kind":"spline","points":[[0,0,0,0],[1,1,1,1]]},"shading":"smooth","highlight":2})"), 200);
  EXPECT_EQ(Get("/api/slice?plane=sagittal&index=3&width=100&region=2,1,10,6"), 200);
  EXPECT_EQ(Post("/api/save", "{}"), 200);
  EXPECT_TRUE(std::filesystem::exists(Dir() + "/saved.seg.nrrd"));
  EXPECT_TRUE(std::filesystem::exists(Dir() + "/saved.label.txt"));
}

TEST_F(StudioServerTest, RejectsWhatItMust) {
  Start();
  for (const char* path : {"/etc/passwd", "/../../etc/passwd", "/%2e%2e/%2e%2e/etc/passwd", "/api", "/api/",
                           "/studio.js/../../etc/passwd", "/index.html/x", "/api/info/x", "/CMakeLists.txt"})
    EXPECT_EQ(Get(path), 404) << path;
  EXPECT_EQ(Get("/api/slice?plane=axial&index=10&width=64"), 400);  // k < 10
  EXPECT_EQ(Get("/api/slice?plane=axial&index=-1"), 400);
  EXPECT_EQ(Get("/api/slice?plane=3d&index=0"), 400);
  EXPECT_EQ(Get("/api/slice?plane=axial&index=0&width=99999"), 400);
  EXPECT_EQ(Get("/api/slice?plane=axial&index=0&region=0,0,50,50"), 400);
  EXPECT_EQ(Get("/api/slice?plane=axial&index=0&evil=1"), 400);
  EXPECT_EQ(Post("/api/op", "{not json"), 400);
  EXPECT_EQ(Post("/api/op", R"({"tool":"paint","plane":"axial","structure":1,"seed":[24,0,0]})"), 400);
  EXPECT_EQ(Post("/api/op", R"({"tool":"paint","plane":"axial","structure":1,"seed":[1,0,0]})", "text/plain"), 415);
  EXPECT_EQ(Post("/api/op", std::string(200 * 1024, ' ')), 413);
  EXPECT_EQ(Get("/api/op"), 404);  // wrong method
  // DNS rebinding: a foreign Host header is refused; so is a POST from a foreign Origin.
  auto foreign = client_->Get("/api/info", httplib::Headers{{"Host", "evil.example:80"}});
  ASSERT_TRUE(foreign);
  EXPECT_EQ(foreign->status, 403);
  auto origin = client_->Post("/api/undo", httplib::Headers{{"Origin", "http://evil.example"}}, "{}", "application/json");
  ASSERT_TRUE(origin);
  EXPECT_EQ(origin->status, 403);
  // The message names the Origin (not the Host header).
  EXPECT_NE(origin->body.find("Origin: a request from the page at 'http://evil.example' is refused"), std::string::npos)
      << origin->body;
}

TEST_F(StudioServerTest, ASecondServerOnTheSamePortFailsToBind) {
  Start();
  SegSession other(SmallImage(), Empty(SmallImage()), DefaultStructures());
  StudioServer second(other, StudioOptions{port_, ""});
  Expected<int> bound = second.Bind();
  ASSERT_FALSE(bound.ok()) << "bound port " << port_ << " a second time (SO_REUSEPORT)";
  EXPECT_EQ(bound.error().ToString(), "port: cannot bind 127.0.0.1:" + std::to_string(port_) +
                                          ": the port is in use (another studio or program listens there); pick "
                                          "another --port, or 0 for a free one");
  EXPECT_EQ(Get("/api/info"), 200) << "the first server still serves";
}

// Slices render in parallel: four slice requests at once are all inside the renderer together. Each
// waits in before_render until all four have arrived (or 20 s have passed); a server that rendered
// one slice at a time (one worker, or an exclusive lock around the render) lets only one in, and the
// peak stays 1.
TEST_F(StudioServerTest, SlicesRenderInParallel) {
  constexpr int kClients = 4;
  std::mutex m;
  std::condition_variable arrived;
  int inside = 0, peak = 0;
  Start("", [&] {
    std::unique_lock lock(m);
    peak = std::max(peak, ++inside);
    arrived.notify_all();
    arrived.wait_for(lock, std::chrono::seconds(20), [&] { return peak >= kClients; });
    --inside;
  });
  std::vector<int> status(kClients, -1);
  std::vector<std::thread> clients;
  for (int c = 0; c < kClients; ++c)
    clients.emplace_back([&, c] {
      httplib::Client client("127.0.0.1", port_);
      client.set_read_timeout(60);
      const auto res = client.Get(("/api/slice?plane=axial&index=" + std::to_string(c) + "&width=64").c_str());
      status[c] = res ? res->status : -1;
    });
  for (std::thread& t : clients) t.join();
  EXPECT_EQ(peak, kClients) << "slices rendered at once";
  for (int c = 0; c < kClients; ++c) EXPECT_EQ(status[c], 200) << "client " << c;
}

// A few seconds: in a Validate suite (STYLE: long tests).
class ValidateStudioServerTest : public StudioServerTest {};

TEST_F(ValidateStudioServerTest, SurvivesThousandsOfRandomRequestsAndTheLogReplays) {
  const std::string log = Dir() + "/fuzz_ops.toml";
  Start(log);
  std::mt19937 rng(2024);
  const std::vector<std::string> paths = {"/",          "/studio.js", "/api/info",  "/api/slice", "/api/op",
                                          "/api/undo",  "/api/redo",  "/api/save",  "/api/stats", "/api/display",
                                          "/api/structure", "/x",      "/api/op/1", "/%00",       "/api/../api/op"};
  const std::vector<std::string> keys = {"tool", "plane", "structure", "seed", "view", "slice", "u", "v",
                                         "radius_mm", "deviation", "statistics", "window", "lower", "upper",
                                         "overwrite", "colormap", "shading", "highlight", "label", "color",
                                         "alpha", "name", "zzz"};
  const std::vector<nlohmann::json> values = {
      0, 1, 3, -1, 7, 23, 1e300, -1e300, 2.5, "paint", "grow", "grow_distance", "grow_threshold", "axial",
      "sagittal", "coronal", "3d", "window", "marked", true, false, nullptr, nlohmann::json::array({1, 2, 3}),
      nlohmann::json::array({5, 5, 5}), nlohmann::json::array({0, 0}), nlohmann::json::object({{"kind", "ramp"}}),
      std::string(300, 'x'), nlohmann::json::array({0.5, 0.5, 0.5})};
  const std::string valid_op =
      R"({"tool":"paint","plane":"axial","structure":3,"seed":[5,5,5],"radius_mm":1.5})";
  int ok = 0, client_errors = 0, answered = 0;
  for (int n = 0; n < 3000; ++n) {
    std::string path = paths[rng() % paths.size()];
    if (path == "/api/slice") {
      path += "?plane=" + std::string(rng() % 2 ? "axial" : "coronal") + "&index=" + std::to_string(int(rng() % 14) - 2) +
              "&width=" + std::to_string(rng() % 300);
      if (rng() % 3 == 0) path += "&region=" + std::to_string(rng() % 30) + ",0,30," + std::to_string(rng() % 30);
    }
    std::string body;
    switch (rng() % 4) {
      case 0: {  // random object of known keys and odd values
        nlohmann::json j = nlohmann::json::object();
        const int count = static_cast<int>(rng() % 8);
        for (int c = 0; c < count; ++c) j[keys[rng() % keys.size()]] = values[rng() % values.size()];
        body = j.dump();
        break;
      }
      case 1: {  // a valid op, mutated byte by byte
        body = valid_op;
        for (int m = static_cast<int>(rng() % 4); m > 0; --m) body[rng() % body.size()] = static_cast<char>(rng() % 256);
        break;
      }
      case 2:  // a truncated valid op
        body = valid_op.substr(0, rng() % valid_op.size());
        break;
      default: {  // a valid op at a random place with a random tool (keeps the session busy)
        nlohmann::json j = {{"tool", values[4 + rng() % 4]}, {"plane", values[12 + rng() % 4]},
                            {"structure", 1 + rng() % 4}, {"seed", {rng() % 24, rng() % 20, rng() % 10}},
                            {"radius_mm", 0.5 + rng() % 3}, {"lower", 50 + rng() % 100}, {"upper", 200 + rng() % 200}};
        body = j.dump();
      }
    }
    const uint32_t method = rng() % 5;
    const char* type = rng() % 10 ? "application/json" : "text/plain";
    httplib::Result res = method == 0   ? client_->Get(path.c_str())
                          : method == 1 ? client_->Put(path.c_str(), body, "application/json")
                          : method == 2 ? client_->Delete(path.c_str())
                                        : client_->Post(path.c_str(), body, type);
    if (!res) {
      ++client_errors;
      continue;
    }
    ++answered;
    EXPECT_TRUE(res->status >= 200 && res->status < 500) << res->status << " " << path << " " << body;
    ok += res->status == 200;
  }
  EXPECT_EQ(client_errors, 0);
  EXPECT_GT(ok, 300);  // plenty of requests did something
  EXPECT_EQ(Get("/api/info"), 200);

  // Garbage at the TCP level: the server drops it and keeps serving.
  for (const char* junk : {"\x16\x03\x01\x02\x00\x01", "GET / HTTP/9.9\r\n\r\n", "POST /api/op HTTP/1.1\r\nContent-Length: 99999999999\r\n\r\n{",
                           "\r\n\r\n\r\n", "GET /\x01\x02 HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n"}) {
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<uint16_t>(port_));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ASSERT_EQ(connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
    ASSERT_GT(send(fd, junk, std::strlen(junk), 0), 0);
    shutdown(fd, SHUT_WR);
    char buf[512];
    while (recv(fd, buf, sizeof buf, 0) > 0) {
    }
    close(fd);
  }
  EXPECT_EQ(Get("/api/info"), 200);

  // Every operation that reached the session is in the ops log: replaying it gives the same labels.
  Expected<SegScript> script = ReadSegScript(log);
  ASSERT_TRUE(script.ok()) << script.error().ToString();
  SegSession replay(SmallImage(), Empty(SmallImage()), script->structures);
  ASSERT_TRUE(replay.Replay(*script, log).ok());
  EXPECT_EQ(replay.labels().data, session_->labels().data);
  EXPECT_GT(script->entries.size(), 100u);
}

}  // namespace
}  // namespace jointsynth::studio
