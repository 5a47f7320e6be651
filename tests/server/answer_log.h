#pragma once
// Records every answer the service tests receive, so that tests/web/check_bodies.mjs can check
// each JSON body against its schema in proto/openapi.yaml (with ajv) after the suites ran.
// Recording is on when $BLUEDART_ANSWER_LOG_DIR is set (ctest sets it): one JSON line per
// answer, {"method", "path", "status", "content_type", "body"}, in DIR/<pid>.jsonl.

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "bluedart/client/client.h"

namespace bluedart::testing {

/// Appends one answer to the log (no-op without $BLUEDART_ANSWER_LOG_DIR). `path` may carry
/// its query; only the path is kept. The body is kept for JSON answers only.
inline void record_answer(std::string_view method, std::string_view path, int status,
                          std::string_view content_type, std::string_view body) {
  const char* dir = std::getenv("BLUEDART_ANSWER_LOG_DIR");
  if (dir == nullptr || *dir == '\0') return;
  const bool is_json = content_type.starts_with("application/json");
  const nlohmann::json line = {
      {"method", method},
      {"path", path.substr(0, path.find('?'))},
      {"status", status},
      {"content_type", content_type},
      {"body", is_json ? std::string(body) : std::string()},
  };
  const std::string text =
      line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  ::mkdir(dir, 0755);  // exists already after the first answer
  const std::string file = std::string(dir) + "/" + std::to_string(::getpid()) + ".jsonl";
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (fd < 0) return;
  const ssize_t written = ::write(fd, text.data(), text.size());
  (void)written;
  ::close(fd);
}

/// Records every answer of a cpp-httplib client (httplib::Client or its implementations).
template <class HttpClient>
void record_answers_of(HttpClient& http) {
  http.set_logger([](const auto& req, const auto& res) {
    record_answer(req.method, req.path, res.status, res.get_header_value("Content-Type"), res.body);
  });
}

/// Client options for a test server on 127.0.0.1:port, answers recorded.
inline client::ClientOptions recorded_client_options(int port) {
  client::ClientOptions options;
  options.server_url = "http://127.0.0.1:" + std::to_string(port);
  options.on_answer = record_answer;
  return options;
}

}  // namespace bluedart::testing
