#include "progress_bar.h"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>

#include "ibl/error.h"

namespace ibl_cli {

namespace {

std::atomic<int> g_interrupts{0};

void on_sigint(int) {
  if (g_interrupts.fetch_add(1) >= 1) _exit(130);
}

// SIGTERM asks for the same orderly stop, but whoever sent it (a scheduler, `timeout`) may
// never send a second: if the work has not unwound within 10 s (blocked in a system call,
// say), SIGALRM's default action ends the process.
void on_sigterm(int) {
  if (g_interrupts.fetch_add(1) >= 1) _exit(143);
  alarm(10);
}

}  // namespace

void install_interrupt_handler() {
  struct sigaction sa {};
  sa.sa_handler = on_sigint;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, nullptr);
  // A polite kill (SIGTERM, as from a job scheduler or `timeout`) is a cancel as well, so the
  // work unwinds and removes its temporaries instead of leaving them behind.
  struct sigaction term = sa;
  term.sa_handler = on_sigterm;
  sigaction(SIGTERM, &term, nullptr);
}
bool interrupted() { return g_interrupts.load() > 0; }

void throw_if_interrupted() {
  if (interrupted()) throw ibl::Error(ibl::ErrorCode::kCancelled, "interrupted; nothing written");
}

ProgressBar::ProgressBar(std::string label)
    : label_(std::move(label)), tty_(isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()) {
  // Again here: a library loaded on first use (OpenImageIO pulls in hundreds) may have put
  // SIGINT back to its default, which would kill the process instead of cancelling.
  install_interrupt_handler();
}

ProgressBar::~ProgressBar() {
  if (tty_ && last_permille_ >= 0) std::fputs("\n", stderr);
}

ibl::ProgressFn ProgressBar::callback() {
  return [this](double fraction) { return update(fraction); };
}

bool ProgressBar::update(double fraction) {
  if (interrupted()) return false;
  if (!tty_) return true;
  const int permille = static_cast<int>(fraction * 1000.0);
  if (permille == last_permille_) return true;
  last_permille_ = permille;
  constexpr int kWidth = 40;
  const int filled = static_cast<int>(fraction * kWidth);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(kWidth, '.');
  std::fprintf(stderr, "\r%s [%s] %5.1f%% %6.1fs", label_.c_str(), bar.c_str(), fraction * 100.0,
               seconds);
  std::fflush(stderr);
  return true;
}

}  // namespace ibl_cli
