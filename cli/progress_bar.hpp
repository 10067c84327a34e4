// A progress bar on stderr for long commands, drawn only on a terminal: "[####......] 3/10 what".
#pragma once

#include <cstddef>
#include <string>

#include <fmt/format.h>

#include "commands.hpp"

namespace maherp::cli {

class progress_bar {
 public:
  // `on` false (e.g. -q) draws nothing; nor does a stderr that is not a terminal.
  progress_bar(io& io, bool on) : io_(io), on_(on && io.err_is_tty) {}
  void operator()(const std::string& what, std::size_t done, std::size_t total) {
    if (!on_ || total == 0) return;
    const std::size_t width = 30;
    const std::size_t filled = width * done / total;
    io_.err << fmt::format("\r\033[K[{}{}] {}/{} {}", std::string(filled, '#'),
                           std::string(width - filled, '.'), done, total, what)
            << std::flush;
    drawn_ = true;
  }
  // Ends the bar's line (when one was drawn).
  void finish() {
    if (drawn_) io_.err << "\n" << std::flush;
  }

 private:
  io& io_;
  bool on_;
  bool drawn_ = false;
};

}  // namespace maherp::cli
