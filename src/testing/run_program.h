#pragma once

// Runs a program as a user would (through the shell) and captures its exit status, stdout and
// stderr: the end-to-end tests of the command line.

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace bodies::testing {

struct ProgramRun {
  int status = -1;  // exit status; -1 when it did not exit normally
  std::string out;  // stdout
  std::string err;  // stderr
};

// `command` is a shell command line ("PROGRAM ARGS").
inline ProgramRun RunProgram(const std::string& command) {
  const auto dir = std::filesystem::temp_directory_path() / "bodies_run_program";
  std::filesystem::create_directories(dir);
  // One file per process: CTest runs the tests of a binary in parallel processes.
  const std::string err_file = (dir / ("stderr" + std::to_string(::getpid()) + ".txt")).string();
  ProgramRun run;
  FILE* pipe = popen((command + " 2>" + err_file).c_str(), "r");
  if (pipe == nullptr) return run;
  std::array<char, 4096> buffer{};
  std::size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    run.out.append(buffer.data(), n);
  const int raw = pclose(pipe);
  run.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  {
    std::ifstream in(err_file);
    run.err.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  std::error_code ec;
  std::filesystem::remove(err_file, ec);
  return run;
}

}  // namespace bodies::testing
