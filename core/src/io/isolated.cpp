#include "io/isolated.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>

namespace bluedart::core::io::detail {
namespace {

// What the child writes: u8 1 and the result, or u8 0, i32 error code, u64 size, message.

std::string prefixed(std::string_view context, const std::string& message) {
  return std::string(context) + ": " + message;
}

bool write_all(int fd, const char* data, std::size_t size) {
  while (size > 0) {
    const ssize_t written = ::write(fd, data, size);
    if (written < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    data += written;
    size -= static_cast<std::size_t>(written);
  }
  return true;
}

// Virtual size of this process in bytes (0 when /proc cannot say). Raw read(2): the child of a
// multithreaded parent should not take stdio locks another thread may have held at fork time.
std::size_t current_address_space() {
  const int fd = ::open("/proc/self/statm", O_RDONLY | O_CLOEXEC);
  if (fd < 0) return 0;
  char text[128] = {};
  const ssize_t got = ::read(fd, text, sizeof(text) - 1);
  ::close(fd);
  if (got <= 0) return 0;
  std::size_t pages = 0;
  for (ssize_t i = 0; i < got && text[i] >= '0' && text[i] <= '9'; ++i) {
    pages = pages * 10 + static_cast<std::size_t>(text[i] - '0');
  }
  const long page = ::sysconf(_SC_PAGESIZE);
  return pages * static_cast<std::size_t>(page > 0 ? page : 4096);
}

long long now_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

rlim_t cpu_seconds(const IsolationLimits& limits) {
  return static_cast<rlim_t>(std::max(1.0, std::round(limits.cpu_seconds)));
}

}  // namespace

// Writes the status byte (1: a result follows) before the first payload byte.
class IsolatedRun {
 public:
  static bool start(ChildWriter& writer) {
    if (writer.started_) return true;
    writer.started_ = true;
    const std::uint8_t ok = 1;
    return write_all(writer.fd_, reinterpret_cast<const char*>(&ok), 1);
  }
  static void arm(ParentReader& reader, int fd, long long deadline_ms) {
    reader.fd_ = fd;
    reader.deadline_ms_ = deadline_ms;
  }
};

bool ChildWriter::write(const void* data, std::size_t size) {
  return IsolatedRun::start(*this) && write_all(fd_, static_cast<const char*>(data), size);
}

bool ParentReader::read(void* out, std::size_t size) {
  char* at = static_cast<char*>(out);
  while (size > 0) {
    const long long left = deadline_ms_ - now_ms();
    if (left <= 0) {
      timed_out_ = true;
      return false;
    }
    pollfd waiting{fd_, POLLIN, 0};
    const int ready = ::poll(&waiting, 1, static_cast<int>(std::min<long long>(left, 1000)));
    if (ready < 0 && errno != EINTR) return false;
    if (ready <= 0) continue;
    const ssize_t got = ::read(fd_, at, size);
    if (got < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      return false;
    }
    if (got == 0) {  // the child ended (or died) early
      ended_ = true;
      return false;
    }
    at += got;
    size -= static_cast<std::size_t>(got);
  }
  return true;
}

namespace {

[[noreturn]] void run_child(int fd, const IsolationLimits& limits,
                            const std::function<Result<void>(ChildWriter&)>& work) {
  ::signal(SIGXCPU, SIG_DFL);
  ::signal(SIGPIPE, SIG_DFL);
  const rlimit no_core{0, 0};
  ::setrlimit(RLIMIT_CORE, &no_core);
  const rlim_t cpu = cpu_seconds(limits);
  const rlimit cpu_limit{cpu, cpu + 1};  // SIGXCPU at the soft limit, SIGKILL a second later
  ::setrlimit(RLIMIT_CPU, &cpu_limit);
  if (const std::size_t inherited = current_address_space(); inherited > 0) {
    const rlim_t total = static_cast<rlim_t>(inherited + limits.memory_bytes);
    const rlimit memory_limit{total, total};
    ::setrlimit(RLIMIT_AS, &memory_limit);
  }

  ChildWriter writer(fd);
  std::int32_t code = static_cast<std::int32_t>(ErrorCode::kInternal);
  std::string message;
  try {
    auto result = work(writer);
    if (result) {
      ::_exit(IsolatedRun::start(writer) ? 0 : 3);
    }
    code = static_cast<std::int32_t>(result.error().code);
    message = result.error().message;
  } catch (const std::bad_alloc&) {
    code = static_cast<std::int32_t>(ErrorCode::kLimitExceeded);
    message = "out of memory";
  } catch (...) {
    message = "the decoder threw an exception";
  }
  if (writer.started()) ::_exit(4);  // failed after part of a result went out
  char header[1 + 4 + 8];
  const std::uint8_t ok = 0;
  const std::uint64_t size = message.size();
  std::memcpy(header, &ok, 1);
  std::memcpy(header + 1, &code, 4);
  std::memcpy(header + 5, &size, 8);
  const bool written =
      write_all(fd, header, sizeof(header)) && write_all(fd, message.data(), message.size());
  ::_exit(written ? 0 : 3);
}

}  // namespace

Result<void> run_isolated(const IsolationLimits& limits,
                          const std::function<Result<void>(ChildWriter&)>& work,
                          const std::function<bool(ParentReader&)>& receive,
                          std::string_view context) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    return make_error(ErrorCode::kInternal,
                      prefixed(context, std::string("cannot create a pipe for the decoder: ") +
                                            std::strerror(errno)));
  }
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int error = errno;
    ::close(fds[0]);
    ::close(fds[1]);
    return make_error(ErrorCode::kInternal,
                      prefixed(context, std::string("cannot start the decoder process: ") +
                                            std::strerror(error)));
  }
  if (pid == 0) {
    ::close(fds[0]);
    run_child(fds[1], limits, work);
  }
  ::close(fds[1]);

  // The CPU limit bounds a busy child; the wall-clock deadline also covers one that is
  // stopped or starved.
  ParentReader reader;
  IsolatedRun::arm(
      reader, fds[0],
      now_ms() +
          static_cast<long long>((4.0 * static_cast<double>(cpu_seconds(limits)) + 10.0) * 1000.0));
  std::uint8_t ok = 0;
  bool received = false;
  std::int32_t code = 0;
  std::string message;
  if (reader.get(ok)) {
    if (ok == 1) {
      received = receive(reader);
    } else {
      std::uint64_t size = 0;
      if (reader.get(code) && reader.get(size) && size <= (1u << 20)) {
        message.resize(size);
        received = reader.read(message.data(), size);
      }
    }
  }
  // A child that is late, or whose result did not read back, would block on the pipe or run
  // on. Killed before the pipe closes, so that it does not die of SIGPIPE instead.
  const bool killed_here = !received && !reader.ended();
  if (killed_here) ::kill(pid, SIGKILL);
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {}

  if (reader.timed_out()) {
    return make_error(ErrorCode::kLimitExceeded,
                      prefixed(context, "the decoder did not finish within its time limit"));
  }
  if (WIFSIGNALED(status)) {
    const int signal_number = WTERMSIG(status);
    // SIGKILL not sent here: the hard CPU limit, a second after the ignored SIGXCPU.
    if (signal_number == SIGXCPU || (signal_number == SIGKILL && !killed_here)) {
      return make_error(
          ErrorCode::kLimitExceeded,
          prefixed(context, "decoding used more than " + std::to_string(cpu_seconds(limits)) +
                                " s of CPU time (the stream is corrupt or "
                                "crafted; limit: decoder_cpu_seconds)"));
    }
    if (signal_number != SIGKILL) {
      return make_error(ErrorCode::kBadInput,
                        prefixed(context, "the decoder crashed on this stream (signal " +
                                              std::to_string(signal_number) + ")"));
    }
  }
  if (!received || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    return make_error(ErrorCode::kInternal,
                      prefixed(context, "the decoder process failed without a result"));
  }
  if (ok == 1) return {};
  if (code < 0 || code > static_cast<std::int32_t>(ErrorCode::kInternal)) {
    code = static_cast<std::int32_t>(ErrorCode::kInternal);
  }
  if (code == static_cast<std::int32_t>(ErrorCode::kLimitExceeded) &&
      message.find("out of memory") != std::string::npos) {
    message =
        prefixed(context, "decoding needed more than " + std::to_string(limits.memory_bytes >> 20) +
                              " MB of memory (the stream is corrupt or crafted; limit: "
                              "decoder_memory_bytes)");
  }
  return make_error(static_cast<ErrorCode>(code), std::move(message));
}

}  // namespace bluedart::core::io::detail
