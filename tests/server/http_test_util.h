// Speaking HTTP to a server under test byte for byte (httplib's client would
// normalise paths and headers), shared by the server tests.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace mannequin::server::testing {

inline const std::string kSecret = "the-secret-outside-the-web-dir";
inline const std::string kAppScript = "console.log('mannequin app');\n";

// A front end to serve under root/web (index.html titled "mannequin" and
// assets/app.js holding kAppScript), and root/secret.txt beside it holding
// kSecret, which the server must never answer with.
inline void writeTestFrontEnd(const std::filesystem::path& root) {
  std::filesystem::create_directories(root / "web" / "assets");
  std::ofstream(root / "web" / "index.html") << "<!doctype html><title>mannequin</title>\n";
  std::ofstream(root / "web" / "assets" / "app.js") << kAppScript;
  std::ofstream(root / "secret.txt") << kSecret;
}

struct RawResponse {
  int status = -1;       // -1: no HTTP answer (could not connect, or closed without one)
  std::string headers;   // status line and headers
  std::string body;
};

// Sends `request` exactly as given on a new connection and reads the answer
// until the server closes it or `timeout_s` passes. Sending stops early,
// without an error, if the server closes first (it may refuse a body part way).
inline RawResponse rawRequest(int port, const std::string& request, int timeout_s = 60) {
  RawResponse out;
  const int sock = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(sock, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0) {
    ::close(sock);
    return out;
  }
  std::size_t sent = 0;
  while (sent < request.size()) {
    const ssize_t n = ::send(sock, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += static_cast<std::size_t>(n);
  }
  std::string response;
  char buffer[65536];
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    pollfd p{sock, POLLIN, 0};
    if (::poll(&p, 1, 200) <= 0) continue;
    const ssize_t n = ::recv(sock, buffer, sizeof(buffer), 0);
    if (n <= 0) break;
    response.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(sock);
  const std::size_t end = response.find("\r\n\r\n");
  if (response.rfind("HTTP/1.1 ", 0) == 0 && response.size() >= 12) out.status = std::stoi(response.substr(9, 3));
  out.headers = response.substr(0, end);
  out.body = end == std::string::npos ? std::string() : response.substr(end + 4);
  return out;
}

inline std::string getRequest(const std::string& target) {
  return "GET " + target + " HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n";
}

// A request with a body; an empty content_type sends no Content-Type.
inline std::string bodyRequest(const std::string& method, const std::string& target, const std::string& content_type,
                               const std::string& body) {
  std::string r = method + " " + target + " HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n";
  if (!content_type.empty()) r += "Content-Type: " + content_type + "\r\n";
  return r + "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
}

// The answer is a refusal that says why: 4xx, JSON {"error": "<message>"},
// the message mentioning `says`.
inline void expectRefusal(const RawResponse& r, int status, const std::string& says) {
  ASSERT_NE(r.status, -1) << "no HTTP answer";
  EXPECT_EQ(r.status, status) << r.body.substr(0, 300);
  EXPECT_NE(r.headers.find("Content-Type: application/json"), std::string::npos) << r.headers;
  const nlohmann::json body = nlohmann::json::parse(r.body, nullptr, false);
  ASSERT_TRUE(body.is_object() && body.contains("error") && body["error"].is_string()) << r.body.substr(0, 300);
  EXPECT_NE(body["error"].get<std::string>().find(says), std::string::npos)
      << "error \"" << body["error"].get<std::string>() << "\" should mention \"" << says << "\"";
}

// A sketch of `strokes` strokes with `points_each` points on a 512 x 512 canvas.
inline nlohmann::json gridSketch(int strokes, int points_each) {
  nlohmann::json s = {{"width", 512}, {"height", 512}, {"strokes", nlohmann::json::array()}};
  for (int i = 0; i < strokes; ++i) {
    nlohmann::json points = nlohmann::json::array();
    for (int k = 0; k < points_each; ++k) points.push_back({100 + 3 * k, 50 + 10 * i});
    s["strokes"].push_back({{"points", points}});
  }
  return s;
}

}  // namespace mannequin::server::testing
