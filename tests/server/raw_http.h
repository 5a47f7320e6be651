#pragma once
// A raw TCP exchange for the tests that must send what no well-behaved client sends (no
// Content-Length, chunked bodies, headers without their body, malformed request lines).

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <string>

#include "answer_log.h"

namespace bluedart::testing {

/// Records the first answer of a raw exchange (answer_log.h): method and path from the
/// request line, Content-Type and the body by its Content-Length.
inline void record_raw(const std::string& request, const std::string& text) {
  const auto method_end = request.find(' ');
  const auto path_end = request.find(' ', method_end + 1);
  const auto headers_end = text.find("\r\n\r\n");
  if (method_end == std::string::npos || path_end == std::string::npos ||
      headers_end == std::string::npos) {
    return;
  }
  const std::string headers = text.substr(0, headers_end);
  const auto header = [&](const std::string& name) {
    const auto at = headers.find("\r\n" + name + ": ");
    if (at == std::string::npos) return std::string();
    const auto from = at + 4 + name.size();
    return headers.substr(from, headers.find("\r\n", from) - from);
  };
  const int status = std::stoi(text.substr(9, 3));
  if (status < 200) return;  // "100 Continue": the final answer follows
  const std::string length = header("Content-Length");
  const std::size_t body_length = length.empty() ? 0 : std::stoul(length);
  record_answer(
      request.substr(0, method_end), request.substr(method_end + 1, path_end - method_end - 1),
      status, header("Content-Type"), std::string_view(text).substr(headers_end + 4, body_length));
}

/// Status code and the whole raw answer.
struct RawAnswer {
  int status = 0;  ///< 0 when nothing parseable came back
  std::string text;
};

/// Sends `request` to 127.0.0.1:port, then reads one answer (or, with `until_closed`, until
/// the server closes the connection), or until `timeout_s` passes without data. Does not send
/// anything after `request`.
inline RawAnswer raw_exchange(int port, const std::string& request, int timeout_s = 5,
                              bool until_closed = false) {
  RawAnswer answer;
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return answer;
  timeval timeout{timeout_s, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
    ::close(fd);
    return answer;
  }
  std::size_t sent = 0;
  while (sent < request.size()) {
    const ssize_t n = ::send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += static_cast<std::size_t>(n);
  }
  char buffer[4096];
  for (;;) {
    const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
    if (n <= 0) break;
    answer.text.append(buffer, static_cast<std::size_t>(n));
    if (until_closed) continue;
    // One answer is enough: stop once headers and the announced body are in.
    const auto end_of_headers = answer.text.find("\r\n\r\n");
    if (end_of_headers != std::string::npos) {
      const auto length_at = answer.text.find("Content-Length: ");
      if (length_at != std::string::npos && length_at < end_of_headers) {
        const std::size_t length = std::stoul(answer.text.substr(length_at + 16));
        if (answer.text.size() >= end_of_headers + 4 + length) break;
      }
    }
  }
  ::close(fd);
  if (answer.text.rfind("HTTP/1.1 ", 0) == 0 && answer.text.size() >= 12) {
    answer.status = std::stoi(answer.text.substr(9, 3));
    record_raw(request, answer.text);
  }
  return answer;
}

/// The body of a raw answer (after the blank line).
inline std::string raw_body(const RawAnswer& answer) {
  const auto end_of_headers = answer.text.find("\r\n\r\n");
  return end_of_headers == std::string::npos ? "" : answer.text.substr(end_of_headers + 4);
}

}  // namespace bluedart::testing
