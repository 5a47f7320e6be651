#include "cli.h"

#include <unistd.h>
#include <charconv>
#include <cmath>
#include <cstdlib>

#include "bluedart/proto/utf8.h"

namespace bluedart::cli {

int exit_code_for(const core::Error& error) {
  switch (error.code) {
    case core::ErrorCode::kInvalidArgument: return kExitUsage;
    case core::ErrorCode::kIoError: return kExitBadInput;
    default: return kExitBadInput;
  }
}

void print_error(std::string_view message) {
  const std::string text = proto::valid_utf8(message);
  std::fprintf(stderr, "bluedart: %s\n", text.c_str());
}

std::optional<unsigned long long> parse_count(std::string_view option, std::string_view text) {
  unsigned long long value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || text.empty()) {
    print_error(std::string(option) + " expects a non-negative integer, got '" + std::string(text) +
                "'");
    return std::nullopt;
  }
  return value;
}

std::optional<double> parse_number(std::string_view option, std::string_view text) {
  const std::string copy(text);
  char* end = nullptr;
  const double value = std::strtod(copy.c_str(), &end);
  if (copy.empty() || end != copy.c_str() + copy.size() || !std::isfinite(value)) {
    print_error(std::string(option) + " expects a number, got '" + copy + "'");
    return std::nullopt;
  }
  return value;
}

bool stderr_is_terminal() { return isatty(STDERR_FILENO) == 1; }

void draw_progress(std::string_view label, double fraction) {
  constexpr int kWidth = 30;
  if (fraction < 0) fraction = 0;
  if (fraction > 1) fraction = 1;
  const int filled = static_cast<int>(fraction * kWidth + 0.5);
  std::fprintf(stderr, "\r%-10.*s [%.*s%*s] %3d%%", static_cast<int>(label.size()), label.data(),
               filled, "##############################", kWidth - filled, "",
               static_cast<int>(fraction * 100 + 0.5));
  std::fflush(stderr);
}

void end_progress() {
  std::fprintf(stderr, "\r\033[K");
  std::fflush(stderr);
}

}  // namespace bluedart::cli
