#include "rdv/common/journal.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cerrno>
#include <condition_variable>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <mutex>
#include <thread>

#include "rdv/common/durable_file.hpp"
#include "rdv/common/error.hpp"

namespace rdv::common {

/// The open file of a Journal, shared with the background syncer (which may still hold it
/// for a moment after the Journal is gone).
struct JournalFile {
  std::mutex mutex;
  std::condition_variable idle;  ///< syncing fell to 0
  int fd = -1;
  bool dirty = false;  ///< appended since the last fdatasync
  int syncing = 0;     ///< fdatasyncs in progress (the fd stays open while > 0)
};

namespace {

std::string os_error(int err) { return std::strerror(err); }

/// Fault injection for the tests (docs/distributed.md, "What is on disk when"): with
/// RDV_TEST_CRASH_AFTER_RECORD="FILE|TEXT|N" in the environment, the process kills itself
/// (SIGKILL) right after the Nth record containing TEXT was appended to a journal whose path
/// contains FILE: the record is written, nothing it precedes has been sent.
void crash_point(const std::filesystem::path& path, const std::string& line) {
  struct Spec {
    std::string file, text;
    long n = 0;
    std::atomic<long> seen{0};
  };
  static Spec* spec = [] () -> Spec* {
    const char* env = std::getenv("RDV_TEST_CRASH_AFTER_RECORD");
    if (!env) return nullptr;
    const std::string v(env);
    const auto a = v.find('|');
    const auto b = a == std::string::npos ? a : v.find('|', a + 1);
    if (b == std::string::npos) return nullptr;
    auto* s = new Spec;  // lives for the process
    s->file = v.substr(0, a);
    s->text = v.substr(a + 1, b - a - 1);
    s->n = std::strtol(v.c_str() + b + 1, nullptr, 10);
    return s;
  }();
  if (!spec || path.string().find(spec->file) == std::string::npos || line.find(spec->text) == std::string::npos) return;
  if (++spec->seen == spec->n) ::raise(SIGKILL);
}

/// Group commit: one thread per process fdatasyncs every journal appended to since its last
/// pass. Appenders never wait for it; while it syncs, new appends gather for the next pass.
class Syncer {
 public:
  static constexpr std::chrono::milliseconds kGroupCommitWindow{20};
  static Syncer& instance() {
    static Syncer s;
    return s;
  }
  void request(const std::shared_ptr<JournalFile>& f) {
    {
      std::lock_guard lock(mutex_);
      queue_.push_back(f);
    }
    cv_.notify_one();
  }
  ~Syncer() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    cv_.notify_one();
    if (thread_.joinable()) thread_.join();
  }

 private:
  Syncer() : thread_([this] { run(); }) {}
  void run() {
    std::unique_lock lock(mutex_);
    while (true) {
      cv_.wait(lock, [this] { return stop_ || !queue_.empty(); });
      // The group-commit window: the appends of the next few milliseconds share one fdatasync,
      // and the appenders' threads are not competing with a sync per record.
      cv_.wait_for(lock, kGroupCommitWindow, [this] { return stop_; });
      std::deque<std::weak_ptr<JournalFile>> batch;
      batch.swap(queue_);
      const bool stopping = stop_;
      lock.unlock();
      for (const auto& weak : batch) {
        const auto f = weak.lock();
        if (!f) continue;
        int fd = -1;
        {
          std::lock_guard file_lock(f->mutex);
          if (f->fd < 0 || !f->dirty) continue;  // closed, or synced in this pass already
          f->dirty = false;
          fd = f->fd;
          ++f->syncing;
        }
        ::fdatasync(fd);  // appends go on meanwhile: they only wait for the page cache
        {
          std::lock_guard file_lock(f->mutex);
          --f->syncing;
        }
        f->idle.notify_all();
      }
      lock.lock();
      if (stopping && queue_.empty()) return;
    }
  }
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::weak_ptr<JournalFile>> queue_;
  bool stop_ = false;
  std::thread thread_;  ///< last: started once the members it uses exist
};

}  // namespace

std::optional<JournalContent> read_journal(const std::filesystem::path& path) {
  const auto text = read_file_if_exists(path);
  if (!text) return std::nullopt;
  JournalContent c;
  std::size_t pos = 0;
  while (pos < text->size()) {
    const std::size_t nl = text->find('\n', pos);
    if (nl == std::string::npos) break;
    std::string line = text->substr(pos, nl - pos);
    if (!line.empty()) {
      try {
        c.records.push_back(nlohmann::json::parse(line));
      } catch (const nlohmann::json::exception&) {
        throw InputError(path.string() + " has an invalid line at byte " + std::to_string(pos));
      }
      c.lines.push_back(std::move(line));
    }
    pos = nl + 1;
  }
  c.valid_bytes = pos;
  c.torn_bytes = text->size() - pos;
  return c;
}

Journal::Journal(const std::filesystem::path& path, Mode mode) : path_(path), file_(std::make_shared<JournalFile>()) {
  int flags = O_RDWR | O_CREAT | O_APPEND | O_CLOEXEC;
  if (mode == Mode::kTruncate) flags |= O_TRUNC;
  const int fd = ::open(path.c_str(), flags, 0644);
  if (fd < 0) throw StorageError("cannot open " + path.string() + ": " + os_error(errno));
  file_->fd = fd;
  struct stat st {};
  if (mode == Mode::kAppend && ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
    // A torn last line (a crash in the middle of a write) is cut off: the next record must
    // start on a line of its own. Scanned backwards from the end for the last newline.
    off_t end = st.st_size;
    off_t valid = 0;
    char chunk[4096];
    while (end > 0) {
      const off_t from = end > static_cast<off_t>(sizeof chunk) ? end - static_cast<off_t>(sizeof chunk) : 0;
      const ssize_t n = ::pread(fd, chunk, static_cast<std::size_t>(end - from), from);
      if (n <= 0) break;
      bool found = false;
      for (ssize_t i = n - 1; i >= 0; --i)
        if (chunk[i] == '\n') {
          valid = from + i + 1;
          found = true;
          break;
        }
      if (found) break;
      end = from;
    }
    if (valid < st.st_size && ::ftruncate(fd, valid) != 0) {
      const int err = errno;
      ::close(fd);
      file_->fd = -1;
      throw StorageError("cannot repair the torn last line of " + path.string() + ": " + os_error(err));
    }
  }
}

Journal::~Journal() {
  std::unique_lock lock(file_->mutex);
  file_->idle.wait(lock, [this] { return file_->syncing == 0; });
  if (file_->fd < 0) return;
  if (file_->dirty) ::fdatasync(file_->fd);
  ::close(file_->fd);
  file_->fd = -1;
}

void Journal::append(const std::string& line) {
  std::string buf;
  buf.reserve(line.size() + 1);
  buf += line;
  buf += '\n';
  {
    std::lock_guard lock(file_->mutex);
    struct stat st {};
    const off_t before = ::fstat(file_->fd, &st) == 0 ? st.st_size : -1;
    std::size_t done = 0;
    while (done < buf.size()) {
      const ssize_t n = ::write(file_->fd, buf.data() + done, buf.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        const int err = n < 0 ? errno : ENOSPC;
        // Never a partial record: cut back to the record before (best effort; if even that
        // fails, the torn line is dropped when the journal is read).
        if (done > 0 && before >= 0) [[maybe_unused]] const int rc = ::ftruncate(file_->fd, before);
        throw StorageError("cannot write " + path_.string() + ": " + os_error(err));
      }
      done += static_cast<std::size_t>(n);
    }
    file_->dirty = true;
  }
  Syncer::instance().request(file_);
  crash_point(path_, line);
}

void Journal::sync() {
  std::lock_guard lock(file_->mutex);
  if (file_->fd < 0 || !file_->dirty) return;
  if (::fdatasync(file_->fd) != 0) throw StorageError("cannot sync " + path_.string() + ": " + os_error(errno));
  file_->dirty = false;
}

}  // namespace rdv::common
