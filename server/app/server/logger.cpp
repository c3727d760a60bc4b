#include "sph/server/logger.h"

#include <unistd.h>

#include <cstdio>
#include <string>

#include "sph/protocol/text.h"

namespace sph::server {
namespace {

const char* level_name(LogLevel level) {
  switch (level) {
    case LogLevel::kError:
      return "error";
    case LogLevel::kWarn:
      return "warning";
    case LogLevel::kInfo:
      return "info";
    case LogLevel::kDebug:
      return "debug";
  }
  return "?";
}

}  // namespace

Logger::Logger(LogLevel level) : level_(level), terminal_(isatty(STDERR_FILENO) == 1) {}

void Logger::write(LogLevel level, std::string_view message) {
  if (!enabled(level)) return;
  std::lock_guard lock(mutex_);
  if (status_shown_) std::fputs("\r\033[K", stderr);
  // One entry, one line: text from clients (names, values) can never forge another line.
  const std::string clean = protocol::is_printable_utf8(message)
                                ? std::string(message)
                                : protocol::escape_unprintable(message);
  std::fprintf(stderr, "sph-server: %s: %s\n", level_name(level), clean.c_str());
  status_shown_ = false;
}

void Logger::status(std::string_view line) {
  if (!terminal_) return;
  std::lock_guard lock(mutex_);
  std::fprintf(stderr, "\r\033[K%.*s", static_cast<int>(line.size()), line.data());
  std::fflush(stderr);
  status_shown_ = true;
}

void Logger::clear_status() {
  std::lock_guard lock(mutex_);
  if (status_shown_) std::fputs("\r\033[K", stderr);
  status_shown_ = false;
}

}  // namespace sph::server
