#include "io/text/atomic_file.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <climits>
#include <csignal>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace pgloc {

namespace fs = std::filesystem;

Status WriteFileAtomic(const std::string& path, const std::string& contents) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (f == nullptr) {
    return IoError("cannot write " + tmp + ": " + std::strerror(errno));
  }
  const size_t n = std::fwrite(contents.data(), 1, contents.size(), f);
  const bool flushed = std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
  const bool closed = std::fclose(f) == 0;
  if (n != contents.size() || !flushed || !closed) {
    std::remove(tmp.c_str());
    return IoError("cannot write " + tmp + ": " + std::strerror(errno));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    return IoError("cannot rename " + tmp + " to " + path + ": " + why);
  }
  return Status::Ok();
}

Status MakeDirectories(const std::string& path) {
  std::error_code ec;
  fs::create_directories(path, ec);
  if (ec)
    return IoError("cannot create directory " + path + ": " + ec.message());
  return Status::Ok();
}

namespace {

// The staging folders open in this process, for the signal handler: fixed
// buffers, published by a flag written last (no allocation in the handler).
constexpr int kSlots = 8;
char g_staged[kSlots][PATH_MAX];
volatile sig_atomic_t g_staged_used[kSlots] = {};

int RegisterStaged(const std::string& path) {
  if (path.size() >= PATH_MAX) return -1;
  for (int i = 0; i < kSlots; ++i) {
    if (g_staged_used[i]) continue;
    std::memcpy(g_staged[i], path.c_str(), path.size() + 1);
    g_staged_used[i] = 1;
    return i;
  }
  return -1;  // more than kSlots at once: only Open()'s stale sweep helps
}

void UnregisterStaged(int slot) {
  if (slot >= 0) g_staged_used[slot] = 0;
}

struct LinuxDirent64 {
  ino64_t d_ino;
  off64_t d_off;
  unsigned short d_reclen;
  unsigned char d_type;
  char d_name[1];  // NUL-terminated, longer than declared (d_reclen)
};

// rm -r with async-signal-safe system calls only. Entries are removed while
// the folder is read, so it is read again until nothing is left (bounded).
void RemoveTreeSignalSafe(int parent_fd, const char* name, int depth) {
  if (depth > 16) return;
  const int fd = ::openat(parent_fd, name,
                          O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) {
    ::unlinkat(parent_fd, name, 0);
    return;
  }
  alignas(8) char buf[4096];
  for (int pass = 0; pass < 64; ++pass) {
    ::lseek(fd, 0, SEEK_SET);
    bool any = false;
    for (;;) {
      const long n = ::syscall(SYS_getdents64, fd, buf, sizeof(buf));
      if (n <= 0) break;
      for (long off = 0; off < n;) {
        const auto* d = reinterpret_cast<const LinuxDirent64*>(buf + off);
        const char* e = buf + off + offsetof(LinuxDirent64, d_name);
        off += d->d_reclen;
        if (e[0] == '.' && (e[1] == '\0' || (e[1] == '.' && e[2] == '\0')))
          continue;
        any = true;
        if (d->d_type == DT_DIR ||
            (::unlinkat(fd, e, 0) != 0 && errno == EISDIR)) {
          RemoveTreeSignalSafe(fd, e, depth + 1);
        }
      }
    }
    if (!any) break;
  }
  ::close(fd);
  ::unlinkat(parent_fd, name, AT_REMOVEDIR);
}

// "<base>.tmp.<pid>" / "<base>.old.<pid>": the pid, else 0.
long StalePid(const std::string& entry, const std::string& prefix) {
  if (entry.rfind(prefix, 0) != 0) return 0;
  const std::string digits = entry.substr(prefix.size());
  if (digits.empty() || digits.size() > 9) return 0;
  for (char c : digits)
    if (c < '0' || c > '9') return 0;
  return std::atol(digits.c_str());
}

bool ProcessIsDead(long pid) {
  return pid != ::getpid() && ::kill(static_cast<pid_t>(pid), 0) != 0 &&
         errno == ESRCH;
}

// What a dead process left beside `dir` (we hold the lock, so no live
// command is using them): staging folders are removed; an old run that was
// renamed aside, with no run in its place, is put back.
void RemoveStale(const fs::path& dir) {
  const fs::path parent =
      dir.parent_path().empty() ? fs::path(".") : dir.parent_path();
  const std::string base = dir.filename().string();
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const std::string name = e.path().filename().string();
    const long tmp_pid = StalePid(name, base + ".tmp.");
    const long old_pid = StalePid(name, base + ".old.");
    std::error_code ec2;
    if (tmp_pid > 0 && ProcessIsDead(tmp_pid)) {
      fs::remove_all(e.path(), ec2);
    } else if (old_pid > 0 && ProcessIsDead(old_pid)) {
      if (!fs::exists(dir, ec2)) {
        fs::rename(e.path(), dir, ec2);
      } else {
        fs::remove_all(e.path(), ec2);
      }
    }
  }
}

// `dir` without trailing separators, and absolute where its last part would
// be "." or "..", so "<dir>.lock" and "<dir>.tmp.<pid>" are its siblings.
fs::path Normalised(const std::string& dir) {
  fs::path p = fs::path(dir).lexically_normal();
  std::string s = p.string();
  while (s.size() > 1 && s.back() == '/') s.pop_back();
  p = s;
  const std::string last = p.filename().string();
  if (last.empty() || last == "." || last == "..") {
    std::error_code ec;
    p = fs::absolute(p, ec).lexically_normal();
    s = p.string();
    while (s.size() > 1 && s.back() == '/') s.pop_back();
    p = s;
  }
  return p;
}

}  // namespace

StatusOr<std::unique_ptr<OutputFolder>> OutputFolder::Open(
    const std::string& dir, Mode mode) {
  if (dir.empty()) return InvalidArgumentError("no output folder given");
  const fs::path path = Normalised(dir);
  if (path.filename().empty() || path == path.root_path()) {
    return InvalidArgumentError(dir + ": cannot be an output folder");
  }
  const fs::path parent =
      path.parent_path().empty() ? fs::path(".") : path.parent_path();
  PGLOC_RETURN_IF_ERROR(MakeDirectories(parent.string()));
  std::unique_ptr<OutputFolder> f(new OutputFolder());
  f->dir_ = path.string();
  f->mode_ = mode;
  f->lock_path_ = f->dir_ + ".lock";
  f->lock_fd_ =
      ::open(f->lock_path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (f->lock_fd_ < 0) {
    return IoError("cannot create lock file " + f->lock_path_ + ": " +
                   std::strerror(errno));
  }
  if (::flock(f->lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    char buf[32] = {};
    const ssize_t n = ::pread(f->lock_fd_, buf, sizeof(buf) - 1, 0);
    const long pid = n > 0 ? std::atol(buf) : 0;
    if (err == EWOULDBLOCK) {
      return IoError(dir + ": in use by another pgloc command (" +
                     (pid > 0 ? "pid " + std::to_string(pid)
                              : std::string("pid unknown")) +
                     ", lock " + f->lock_path_ +
                     "); wait for it to finish or choose another --out");
    }
    return IoError("cannot lock " + f->lock_path_ + ": " + std::strerror(err));
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(f->lock_fd_, 0) != 0 ||
      ::pwrite(f->lock_fd_, pid.data(), pid.size(), 0) !=
          static_cast<ssize_t>(pid.size())) {
    return IoError("cannot write " + f->lock_path_ + ": " +
                   std::strerror(errno));
  }
  RemoveStale(path);
  std::error_code ec;
  if (fs::exists(path, ec) && !fs::is_directory(path, ec)) {
    return IoError(dir + ": exists and is not a folder");
  }
  if (mode == Mode::kInPlace) {
    f->write_dir_ = f->dir_;
    PGLOC_RETURN_IF_ERROR(MakeDirectories(f->write_dir_));
    return f;
  }
  f->write_dir_ = f->dir_ + ".tmp." + std::to_string(::getpid());
  fs::remove_all(f->write_dir_, ec);
  f->slot_ = RegisterStaged(f->write_dir_);
  PGLOC_RETURN_IF_ERROR(MakeDirectories(f->write_dir_));
  return f;
}

OutputFolder::~OutputFolder() {
  if (mode_ == Mode::kReplace && !committed_ && !write_dir_.empty()) {
    std::error_code ec;
    fs::remove_all(write_dir_, ec);
  }
  UnregisterStaged(slot_);
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the flock
}

Status OutputFolder::Commit() {
  if (mode_ == Mode::kInPlace || committed_) return Status::Ok();
  PGLOC_RETURN_IF_ERROR(TestStopPoint("staged"));
  std::error_code ec;
  if (!fs::exists(dir_, ec)) {
    if (std::rename(write_dir_.c_str(), dir_.c_str()) != 0) {
      return IoError("cannot rename " + write_dir_ + " to " + dir_ + ": " +
                     std::strerror(errno));
    }
    committed_ = true;
    UnregisterStaged(slot_);
    return Status::Ok();
  }
  // The new run and the old one swap places in one step; the staging name
  // then holds the old run, removed below.
  if (::renameat2(AT_FDCWD, write_dir_.c_str(), AT_FDCWD, dir_.c_str(),
                  RENAME_EXCHANGE) != 0) {
    if (errno != EINVAL && errno != ENOSYS && errno != EOPNOTSUPP) {
      return IoError("cannot replace " + dir_ + " by " + write_dir_ + ": " +
                     std::strerror(errno));
    }
    // No atomic exchange on this file system: the old run goes aside first
    // (a crash between the renames is repaired by the next Open).
    const std::string old = dir_ + ".old." + std::to_string(::getpid());
    if (std::rename(dir_.c_str(), old.c_str()) != 0) {
      return IoError("cannot rename " + dir_ + " to " + old + ": " +
                     std::strerror(errno));
    }
    if (std::rename(write_dir_.c_str(), dir_.c_str()) != 0) {
      const std::string why = std::strerror(errno);
      std::rename(old.c_str(), dir_.c_str());
      return IoError("cannot rename " + write_dir_ + " to " + dir_ + ": " +
                     why);
    }
    fs::remove_all(old, ec);
  } else {
    fs::remove_all(write_dir_, ec);  // the previous run
  }
  committed_ = true;
  UnregisterStaged(slot_);
  return Status::Ok();
}

void RemoveStagedOutputsForSignal() {
  for (int i = 0; i < kSlots; ++i) {
    if (g_staged_used[i]) RemoveTreeSignalSafe(AT_FDCWD, g_staged[i], 0);
  }
}

Status TestStopPoint(const char* point) {
  const char* env = std::getenv("PGLOC_TEST_STOP_AT");
  if (env == nullptr) return Status::Ok();
  const std::string spec = env;
  const size_t colon = spec.find(':');
  if (colon == std::string::npos || spec.substr(0, colon) != point)
    return Status::Ok();
  std::string action = spec.substr(colon + 1);
  long nth = 1;
  const size_t at = action.find('@');
  if (at != std::string::npos) {
    nth = std::strtol(action.c_str() + at + 1, nullptr, 10);
    action.resize(at);
  }
  // Hits of the named point in this process (threads of a sweep included).
  static std::atomic<long> hits{0};
  if (++hits != nth) return Status::Ok();
  if (action == "TERM") std::raise(SIGTERM);
  if (action == "INT") std::raise(SIGINT);
  if (action == "KILL") std::raise(SIGKILL);
  if (action == "STOP") {
    // Tell a waiting test (blocks until it opens the FIFO), then stop,
    // holding the locks till SIGCONT.
    if (const char* ready = std::getenv("PGLOC_TEST_STOP_READY")) {
      std::ofstream fifo(ready);
      fifo << "stopped " << ::getpid() << "\n";
    }
    std::raise(SIGSTOP);
  }
  if (action == "error") {
    return IoError(std::string("injected failure at '") + point +
                   "' (PGLOC_TEST_STOP_AT)");
  }
  return Status::Ok();
}

}  // namespace pgloc
