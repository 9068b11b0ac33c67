#include "experiments/output_dir.h"

#include <fstream>
#include <random>
#include <stdexcept>
#include <system_error>

#include <unistd.h>

namespace torsomorph {

namespace fs = std::filesystem;

OutputDir::OutputDir(fs::path destination) : destination_(std::move(destination)) {
  if (destination_.empty()) throw std::invalid_argument("output folder: empty path");
  if (fs::exists(destination_) && !fs::is_directory(destination_)) {
    throw std::invalid_argument(destination_.string() + ": exists and is not a folder");
  }
  fs::path parent = fs::absolute(destination_).parent_path();
  fs::create_directories(parent);
  const std::string base = "." + destination_.filename().string() + ".partial-" + std::to_string(::getpid()) + "-";
  std::random_device rd;
  for (int attempt = 0; attempt < 100; ++attempt) {
    fs::path candidate = parent / (base + std::to_string(rd() % 1000000));
    std::error_code ec;
    if (fs::create_directory(candidate, ec)) {
      staging_ = candidate;
      return;
    }
  }
  throw std::runtime_error("could not create a temporary folder in " + parent.string());
}

OutputDir::~OutputDir() {
  if (!committed_ && !staging_.empty()) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

void OutputDir::write(const std::string& name, const std::string& content) const {
  const fs::path p = file(name);
  fs::create_directories(p.parent_path());
  std::ofstream out(p, std::ios::binary);
  out << content;
  if (!out) throw std::runtime_error("could not write " + p.string());
}

void OutputDir::commit() {
  std::error_code ec;
  fs::path old;
  if (fs::exists(destination_)) {
    old = staging_.string() + ".old";
    fs::rename(destination_, old);
  }
  fs::rename(staging_, destination_, ec);
  if (ec) {
    if (!old.empty()) fs::rename(old, destination_);
    throw std::runtime_error("could not move the results to " + destination_.string() + ": " + ec.message());
  }
  committed_ = true;
  if (!old.empty()) fs::remove_all(old, ec);
}

}  // namespace torsomorph
