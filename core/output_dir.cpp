#include "core/output_dir.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <random>
#include <set>
#include <sstream>
#include <system_error>

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "core/errors.h"

namespace torsomorph {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kMarkerFormat = "torsomorph-result/1";
// A staging folder whose owner is alive is left alone unless it is older than this (the pid
// may have been reused).
constexpr auto kStaleAge = std::chrono::hours(24);

// ---- Removal of staging folders from a signal handler -------------------------------------
// Only async-signal-safe calls: openat, getdents64, unlinkat, close.

constexpr int kSlots = 8;
constexpr size_t kPathMax = 4096;
char g_paths[kSlots][kPathMax];
volatile std::sig_atomic_t g_used[kSlots];
bool g_handlers_installed = false;

// The fixed head of a getdents64 record; the name follows it.
struct LinuxDirent64 {
  unsigned long long d_ino;
  long long d_off;
  unsigned short d_reclen;
  unsigned char d_type;
};
constexpr size_t kDirentName = offsetof(LinuxDirent64, d_type) + 1;

void remove_tree_at(int parent_fd, const char* name, int depth) {
  if (unlinkat(parent_fd, name, 0) == 0) return;
  if (depth > 32) return;
  const int fd = openat(parent_fd, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return;
  for (int pass = 0; pass < 4; ++pass) {
    alignas(8) char buf[4096];
    bool removed = false;
    for (;;) {
      const long n = syscall(SYS_getdents64, fd, buf, sizeof buf);
      if (n <= 0) break;
      for (long off = 0; off < n;) {
        const LinuxDirent64* d = reinterpret_cast<const LinuxDirent64*>(buf + off);
        const char* name = buf + off + kDirentName;
        off += d->d_reclen;
        if (name[0] == '.' && (name[1] == 0 || (name[1] == '.' && name[2] == 0))) continue;
        remove_tree_at(fd, name, depth + 1);
        removed = true;
      }
    }
    if (unlinkat(parent_fd, name, AT_REMOVEDIR) == 0 || !removed) break;
    lseek(fd, 0, SEEK_SET);
  }
  close(fd);
}

void on_signal(int sig) {
  for (int i = 0; i < kSlots; ++i) {
    if (g_used[i]) remove_tree_at(AT_FDCWD, g_paths[i], 0);
  }
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

int register_for_signals(const fs::path& p) {
  if (!g_handlers_installed) {
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
      struct sigaction sa {};
      sa.sa_handler = on_signal;
      sigemptyset(&sa.sa_mask);
      sigaction(sig, &sa, nullptr);
    }
    g_handlers_installed = true;
  }
  const std::string s = p.string();
  if (s.size() + 1 > kPathMax) return -1;
  for (int i = 0; i < kSlots; ++i) {
    if (g_used[i]) continue;
    std::memcpy(g_paths[i], s.c_str(), s.size() + 1);
    g_used[i] = 1;
    return i;
  }
  return -1;
}

void unregister(int slot) {
  if (slot >= 0) g_used[slot] = 0;
}

// ---- Paths ------------------------------------------------------------------------------

[[noreturn]] void refuse(const OutputOptions& o, const fs::path& p, const std::string& problem) {
  const std::string shown = display_path(p);
  throw InputError(o.option + " " + (shown.empty() ? "\"\"" : shown), "", problem);
}

// The destination without trailing slashes, refusing what cannot name a new folder.
fs::path clean_destination(const fs::path& given, const OutputOptions& o) {
  std::string s = given.string();
  if (s.empty()) refuse(o, given, "is empty: give the name of a new folder or of an earlier result folder");
  while (s.size() > 1 && s.back() == '/') s.pop_back();
  const fs::path p(s);
  const std::string last = p.filename().string();
  if (s == "/" || last == "." || last == ".." || last.empty()) {
    refuse(o, given, "names an existing folder that is not a result (the current, parent or root folder): give the name of a new folder");
  }
  return fs::absolute(p).lexically_normal();
}

bool inside_or_equal(const fs::path& inner, const fs::path& outer) {
  auto i = inner.begin(), o = outer.begin();
  for (; o != outer.end(); ++o, ++i) {
    if (o->empty()) continue;  // trailing separator
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}

fs::path canonical_or_self(const fs::path& p) {
  std::error_code ec;
  fs::path c = fs::weakly_canonical(fs::absolute(p), ec);
  return ec ? fs::absolute(p).lexically_normal() : c;
}

std::string staging_prefix(const fs::path& dest) { return "." + dest.filename().string() + ".partial-"; }

// Relative paths of every entry below `dir` (folders end with '/').
std::set<std::string> entries(const fs::path& dir) {
  std::set<std::string> out;
  for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator(); ++it) {
    std::string rel = fs::relative(it->path(), dir).string();
    if (it->is_directory() && !it->is_symlink()) rel += "/";
    out.insert(rel);
  }
  return out;
}

json read_marker(const fs::path& dir, std::string& problem) {
  const fs::path m = dir / kResultMarker;
  std::error_code ec;
  if (!fs::is_regular_file(fs::symlink_status(m, ec))) {
    problem = "is a folder that torsomorph did not write (no " + std::string(kResultMarker) + " marker)";
    return {};
  }
  std::ifstream in(m, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  json j = json::parse(s.str(), nullptr, false);
  if (!j.is_object() || !j.contains("format") || j["format"] != kMarkerFormat || !j.contains("files") || !j["files"].is_array()) {
    problem = "has a " + std::string(kResultMarker) + " marker that torsomorph cannot read";
    return {};
  }
  return j;
}

// Removes a folder of ours: a staging folder or a replaced result (both carry the marker).
void remove_ours(const fs::path& dir) {
  std::error_code ec;
  if (fs::is_regular_file(fs::symlink_status(dir / kResultMarker, ec))) fs::remove_all(dir, ec);
}

// Stale staging folders of `dest` beside it: their owner process is gone, or they are old.
void sweep(const fs::path& dest) {
  const std::string prefix = staging_prefix(dest);
  std::error_code ec;
  for (fs::directory_iterator it(dest.parent_path(), ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    const long pid = std::strtol(name.c_str() + prefix.size(), nullptr, 10);
    if (pid == ::getpid()) continue;
    const bool gone = pid <= 0 || (::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH);
    std::error_code tec;
    const auto age = fs::file_time_type::clock::now() - fs::last_write_time(it->path(), tec);
    if (gone || (!tec && age > kStaleAge)) remove_ours(it->path());
  }
}

// `shown` is the destination as the user gave it, for messages.
void check_destination(const fs::path& dest, const std::string& shown, const OutputOptions& o) {
  const fs::path canon = canonical_or_self(dest);
  for (const fs::path& input : o.inputs) {
    if (input.empty()) continue;
    const fs::path ci = canonical_or_self(input);
    if (inside_or_equal(ci, canon)) refuse(o, shown, "holds an input of this run (" + display_path(input) + "): choose another folder");
    if (fs::is_directory(ci) && inside_or_equal(canon, ci)) {
      refuse(o, shown, "lies inside the input folder " + display_path(input) + ": choose a folder outside it");
    }
  }
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(dest, ec);
  if (fs::is_symlink(st)) refuse(o, shown, "is a symbolic link: give the folder itself");
  if (fs::exists(st)) {
    if (!fs::is_directory(st)) refuse(o, shown, "exists and is not a folder");
    const std::string why = replaceable_result_problem(dest, o.command);
    if (!why.empty()) refuse(o, shown, why + "; it is left as it is: choose another " + o.option + " or move it away");
  }
}

}  // namespace

std::string replaceable_result_problem(const fs::path& dir, const std::string& command) {
  std::string problem;
  const json m = read_marker(dir, problem);
  if (!problem.empty()) return problem;
  const std::string cmd = m.value("command", std::string());
  if (cmd != command) return "is a result of 'torsomorph " + cmd + "', not of 'torsomorph " + command + "'";
  std::set<std::string> listed{kResultMarker};
  for (const json& f : m["files"]) {
    if (!f.is_string()) return "has a " + std::string(kResultMarker) + " marker that torsomorph cannot read";
    std::string rel = f.get<std::string>();
    listed.insert(rel);
    for (size_t k = rel.find('/'); k != std::string::npos; k = rel.find('/', k + 1)) listed.insert(rel.substr(0, k + 1));
  }
  std::vector<std::string> extra;
  try {
    for (const std::string& e : entries(dir)) {
      if (!listed.count(e)) extra.push_back(e);
    }
  } catch (const fs::filesystem_error& e) {
    return std::string("cannot be read (") + e.code().message() + ")";
  }
  if (!extra.empty()) {
    std::string list;
    for (size_t i = 0; i < extra.size() && i < 3; ++i) list += (i ? ", " : "") + display_path(extra[i]);
    if (extra.size() > 3) list += " and " + std::to_string(extra.size() - 3) + " more";
    return "is a torsomorph result that now also holds files torsomorph did not write (" + list + ")";
  }
  return "";
}

OutputDir::OutputDir(const fs::path& destination, OutputOptions options) : options_(std::move(options)) {
  destination_ = clean_destination(destination, options_);
  given_ = destination.string();
  while (given_.size() > 1 && given_.back() == '/') given_.pop_back();
  check_destination(destination_, given_, options_);
  for (const std::string& suffix : options_.alternative_suffixes) check_destination(destination_.string() + suffix, given_ + suffix, options_);

  const fs::path parent = destination_.parent_path();
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec || !fs::is_directory(parent)) {
    refuse(options_, destination, "cannot create its parent folder " + display_path(parent) + " (" +
                                      (ec ? ec.message() : std::string("a file is in the way")) + ")");
  }
  sweep(destination_);
  for (const std::string& suffix : options_.alternative_suffixes) sweep(destination_.string() + suffix);

  const std::string base = staging_prefix(destination_) + std::to_string(::getpid()) + "-";
  std::random_device rd;
  int error = 0;
  for (int attempt = 0; attempt < 100; ++attempt) {
    const fs::path candidate = parent / (base + std::to_string(rd() % 1000000));
    slot_ = register_for_signals(candidate);
    if (::mkdir(candidate.c_str(), 0755) == 0) {
      staging_ = candidate;
      break;
    }
    error = errno;
    unregister(slot_);
    slot_ = -1;
    if (error != EEXIST) break;
  }
  if (staging_.empty()) refuse(options_, destination, "cannot write in " + display_path(parent) + " (" + std::strerror(error) + ")");
  // The marker from the start: the sweep of a later run recognizes the folder as ours.
  write(kResultMarker, json{{"format", kMarkerFormat}, {"command", options_.command}, {"state", "partial"},
                            {"pid", ::getpid()}, {"files", json::array()}}.dump() + "\n");
}

OutputDir::~OutputDir() {
  if (!committed_ && !staging_.empty()) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
  unregister(slot_);
}

void OutputDir::write(const std::string& name, const std::string& content) const {
  const fs::path p = file(name);
  fs::create_directories(p.parent_path());
  std::ofstream out(p, std::ios::binary);
  out << content;
  out.close();
  if (!out) throw std::runtime_error("could not write " + display_path(p));
}

fs::path OutputDir::commit(const std::string& suffix) {
  if (committed_) throw std::logic_error("OutputDir::commit called twice");
  if (!suffix.empty() &&
      std::find(options_.alternative_suffixes.begin(), options_.alternative_suffixes.end(), suffix) == options_.alternative_suffixes.end()) {
    throw std::logic_error("OutputDir::commit: undeclared suffix " + suffix);
  }
  const fs::path dest = suffix.empty() ? destination_ : fs::path(destination_.string() + suffix);
  json files = json::array();
  for (const std::string& e : entries(staging_)) {
    if (e != kResultMarker && e.back() != '/') files.push_back(display_path(e));
  }
  write(kResultMarker, json{{"format", kMarkerFormat}, {"command", options_.command}, {"state", "complete"},
                            {"files", files}}.dump(1) + "\n");

  // Checked again: the destination may have changed while the run worked.
  check_destination(dest, given_ + suffix, options_);
  if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, dest.c_str(), RENAME_NOREPLACE) != 0) {
    const int e = errno;
    if (e == EEXIST || e == ENOTEMPTY) {
      if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, dest.c_str(), RENAME_EXCHANGE) != 0) {
        const int x = errno;
        if (x != EINVAL && x != ENOSYS) {
          throw std::runtime_error("could not move the results to " + display_path(dest) + ": " + std::strerror(x));
        }
        // A file system without atomic exchange: move the old result aside first.
        const fs::path aside = staging_.string() + ".old";
        if (std::rename(dest.c_str(), aside.c_str()) != 0 || std::rename(staging_.c_str(), dest.c_str()) != 0) {
          const int y = errno;
          std::rename(aside.c_str(), dest.c_str());
          throw std::runtime_error("could not move the results to " + display_path(dest) + ": " + std::strerror(y));
        }
        remove_ours(aside);
      } else {
        remove_ours(staging_);  // now the earlier result
      }
    } else if (e == EINVAL || e == ENOSYS) {
      if (std::rename(staging_.c_str(), dest.c_str()) != 0) {
        throw std::runtime_error("could not move the results to " + display_path(dest) + ": " + std::strerror(errno));
      }
    } else {
      throw std::runtime_error("could not move the results to " + display_path(dest) + ": " + std::strerror(e));
    }
  }
  committed_ = true;
  unregister(slot_);
  slot_ = -1;
  return dest;
}

fs::path check_output_file(const fs::path& file, bool overwrite, const std::string& option) {
  const std::string s = file.string();
  OutputOptions o;
  o.option = option;
  if (s.empty()) refuse(o, file, "is empty: give the name of the file to write");
  if (s.back() == '/') refuse(o, file, "ends with a slash: give the name of the file to write, not a folder");
  const fs::path p = fs::absolute(file).lexically_normal();
  std::error_code ec;
  const fs::file_status st = fs::status(p, ec);
  if (fs::is_directory(st)) refuse(o, file, "is a folder: give the name of the file to write");
  if (fs::exists(st)) {
    if (!fs::is_regular_file(st)) refuse(o, file, "exists and is not a regular file");
    if (!overwrite) refuse(o, file, "exists: it is left as it is (pass --force to replace it)");
  }
  for (fs::path up = p.parent_path(); !up.empty(); up = up.parent_path()) {
    const fs::file_status u = fs::status(up, ec);
    if (fs::exists(u)) {
      if (!fs::is_directory(u)) refuse(o, file, "cannot be created: " + display_path(up) + " is a file");
      break;
    }
    if (up == up.parent_path()) break;
  }
  return p;
}

void write_file_atomically(const fs::path& file, const std::string& content, bool overwrite, const std::string& option) {
  const fs::path p = check_output_file(file, overwrite, option);
  OutputOptions o;
  o.option = option;
  std::error_code ec;
  const fs::path parent = p.parent_path();
  fs::create_directories(parent, ec);
  if (ec || !fs::is_directory(parent)) {
    refuse(o, file, "cannot create its folder " + display_path(parent) + " (" + (ec ? ec.message() : std::string("a file is in the way")) + ")");
  }
  const fs::path tmp = parent / ("." + p.filename().string() + ".partial-" + std::to_string(::getpid()));
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) refuse(o, file, "cannot write in " + display_path(parent) + " (" + std::strerror(errno) + ")");
    out << content;
    out.close();
    if (!out) {
      fs::remove(tmp, ec);
      throw std::runtime_error("could not write " + display_path(tmp));
    }
  }
  if (std::rename(tmp.c_str(), p.c_str()) != 0) {
    const int e = errno;
    fs::remove(tmp, ec);
    throw std::runtime_error("could not write " + display_path(p) + ": " + std::strerror(e));
  }
}

}  // namespace torsomorph
