// Fuzz target for the wire parsers (proto): job status, job list, spectrum and error
// documents, submit query strings and `?wait=` durations. Any bytes give an error value or a result, never a crash; a parsed
// document written back and parsed again must be equal (the mapping loses nothing).
//
// The first byte picks the parser; the rest is its input. The entry point is libFuzzer's;
// tests/fuzz/fuzz_driver.cpp runs it without libFuzzer.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "bluedart/proto/error.h"
#include "bluedart/proto/job.h"
#include "bluedart/proto/options.h"
#include "bluedart/proto/spectrum.h"

namespace {

using namespace bluedart::proto;

// "a=1&b=2" into parameters, as an HTTP library would (no percent-decoding needed here).
QueryParams split_query(std::string_view text) {
  QueryParams params;
  while (!text.empty()) {
    const auto amp = text.find('&');
    const std::string_view item = text.substr(0, amp);
    const auto eq = item.find('=');
    params.emplace(std::string(item.substr(0, eq)),
                   eq == std::string_view::npos ? "" : std::string(item.substr(eq + 1)));
    if (amp == std::string_view::npos) break;
    text.remove_prefix(amp + 1);
  }
  return params;
}

void check(bool condition) {
  if (!condition) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string_view input(reinterpret_cast<const char*>(data) + 1, size - 1);
  switch (data[0] % 6) {
    case 0:
      if (auto status = parse_job_status(input)) {
        const auto again = parse_job_status(to_text(to_json(*status)));
        check(again.has_value() && *again == *status);
      }
      break;
    case 1:
      if (auto spectrum = parse_spectrum(input)) {
        const auto again = parse_spectrum(to_text(to_json(*spectrum)));
        check(again.has_value() && *again == *spectrum);
      }
      break;
    case 2:
      if (auto error = parse_error_body(input)) {
        const auto again = parse_error_body(error_body(*error));
        check(again.has_value() && *again == *error);
      }
      break;
    case 3:
      if (auto options = parse_sample_options(split_query(input))) {
        check(validate(*options).has_value());
        const auto again = parse_sample_options(split_query(to_query_string(*options)));
        check(again.has_value() && *again == *options);
      }
      break;
    case 4:
      if (auto list = parse_job_list(input)) {
        const auto again = parse_job_list(to_text(to_json(*list)));
        check(again.has_value() && *again == *list);
      }
      break;
    default:
      if (auto wait = parse_wait(input)) {
        check(wait->count() >= 0 && *wait <= kMaxWait);
        check(parse_wait(std::to_string(wait->count()) + "ms") == wait);
      }
      break;
  }
  return 0;
}
