// Files in unit tests: a whole file's bytes, and a fresh scratch path per test process.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace maherp::test {

// The file's bytes ("" when it cannot be read).
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// TMPDIR/maherp_<suite>_test_<pid>/<name>, removed if it exists; its parent folder is created.
inline std::filesystem::path scratch(const std::string& suite, const std::string& name) {
  namespace fs = std::filesystem;
  fs::path p = fs::temp_directory_path() / ("maherp_" + suite + "_test_" + std::to_string(::getpid())) / name;
  fs::remove_all(p);
  fs::create_directories(p.parent_path());
  return p;
}

}  // namespace maherp::test
