// `maherp train ...`: runs maherp-train, the separately built training tool (libtorch), found
// beside this executable, so that the maherp tool itself never loads libtorch.
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "commands.hpp"

namespace maherp::cli {
namespace {

int run_train(std::span<const std::string_view> argv, io& io) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path self = fs::read_symlink("/proc/self/exe", ec);
  fs::path tool = ec ? fs::path("maherp-train") : self.parent_path() / "maherp-train";
  if (!fs::exists(tool)) {
    io.err << "maherp train: the training tool is not built (" << tool.string()
           << " is missing): install libtorch with MAHERP_WITH_TRAINING=1 scripts/install-deps.sh and configure "
              "with -DMAHERP_BUILD_TRAINING=ON (the dev and release presets do)\n";
    return exit_input_errors;
  }
  std::vector<std::string> args{tool.string()};
  for (auto a : argv) args.emplace_back(a);
  std::vector<char*> c;
  for (auto& a : args) c.push_back(a.data());
  c.push_back(nullptr);
  io.out.flush();
  io.err.flush();
  ::execv(tool.c_str(), c.data());
  io.err << "maherp train: cannot run " << tool.string() << ": " << std::strerror(errno) << "\n";
  return exit_input_errors;
}

const registrar reg({"train", "train a forecaster, classifier or baseline on a data set (libtorch)", &run_train});

}  // namespace
}  // namespace maherp::cli
