// The server's log: levelled lines on stderr, plus one self-overwriting status line when
// stderr is a terminal. Thread-safe; passed by reference (no global logger).
#pragma once

#include <mutex>
#include <string>
#include <string_view>

namespace sph::server {

enum class LogLevel { kError = 0, kWarn = 1, kInfo = 2, kDebug = 3 };

class Logger {
 public:
  explicit Logger(LogLevel level = LogLevel::kInfo);

  bool enabled(LogLevel level) const { return level <= level_; }
  void error(std::string_view message) { write(LogLevel::kError, message); }
  void warn(std::string_view message) { write(LogLevel::kWarn, message); }
  void info(std::string_view message) { write(LogLevel::kInfo, message); }
  void debug(std::string_view message) { write(LogLevel::kDebug, message); }
  void write(LogLevel level, std::string_view message);

  // Replaces the status line (no-op unless stderr is a terminal).
  void status(std::string_view line);
  void clear_status();
  bool is_terminal() const { return terminal_; }

 private:
  LogLevel level_;
  bool terminal_;
  bool status_shown_ = false;
  std::mutex mutex_;
};

}  // namespace sph::server
