// A text progress bar on stderr for terminals, and Ctrl-C as a cancel request.
#pragma once

#include <chrono>
#include <string>

#include "ibl/progress.h"

namespace ibl_cli {

// Installs a SIGINT (and SIGTERM) handler that asks running work to stop (the work then unwinds and
// removes its temporary files); a second Ctrl-C exits at once.
void install_interrupt_handler();
bool interrupted();
// Throws Error(kCancelled) after a Ctrl-C: for the commands' last step before their outputs go
// in place, and for those whose work takes no progress callback.
void throw_if_interrupted();

class ProgressBar {
 public:
  // Draws only when stderr is a terminal; always honours Ctrl-C.
  explicit ProgressBar(std::string label);
  ~ProgressBar();
  // The callback to hand to the library.
  ibl::ProgressFn callback();

 private:
  bool update(double fraction);
  std::string label_;
  bool tty_;
  int last_permille_ = -1;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace ibl_cli
