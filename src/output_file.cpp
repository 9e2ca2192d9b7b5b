// Output files put in place atomically (a temporary file, then a rename) and durably (fsync of the
// file before the rename and of the directory after); through symbolic links, keeping the replaced
// file's mode; pipes and devices written through.
#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "dhik/error.hpp"
#include "dhik/io.hpp"

namespace dhik::io {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw Error(ErrorContext{path, {}, {}, {}, {}}, what);
}

constexpr std::size_t kBufferSize = 1 << 16;

/// Where a path's symbolic links lead (each relative one from its link's folder), so that a link
/// is written through, not replaced; a path that is no link is itself.
std::string resolve_links(const std::string& path) {
  namespace fs = std::filesystem;
  fs::path p = path;
  for (int hop = 0;; ++hop) {
    std::error_code ec;
    if (!fs::is_symlink(fs::symlink_status(p, ec)) || ec) return p.string();
    if (hop == 40) fail(path, "cannot write the output file: too many levels of symbolic links");
    fs::path target = fs::read_symlink(p, ec);
    if (ec) fail(path, fmt::format("cannot read the symbolic link: {}", ec.message()));
    p = target.is_absolute() ? target : p.parent_path() / target;
  }
}

}  // namespace

OutputFile::OutputFile(std::string path) : path_(path.empty() ? std::string("-") : std::move(path)) {
  buffer_.reserve(kBufferSize);
  if (path_ == "-") {
    fd_ = 1;
    return;
  }
  struct stat st {};
  if (::stat(path_.c_str(), &st) == 0) {  // the kernel follows the links, /proc's too
    if (S_ISDIR(st.st_mode)) fail(path_, "cannot write the output file: it is a directory");
    if (!S_ISREG(st.st_mode)) {
      // A pipe, a terminal, a device (/dev/stdout, /dev/null): written through, as standard output
      // is; there is no file to replace.
      fd_ = ::open(path_.c_str(), O_WRONLY | O_CLOEXEC);
      if (fd_ < 0) fail(path_, fmt::format("cannot write the output file: {}", std::strerror(errno)));
      stream_ = true;
      return;
    }
    keep_mode_ = true;
    mode_ = st.st_mode & 07777;
    uid_ = st.st_uid;
    gid_ = st.st_gid;
  }
  target_ = resolve_links(path_);  // the regular file (or the new one) that the rename replaces
  tmp_ = fmt::format("{}.tmp{}", target_, static_cast<long>(::getpid()));
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd_ < 0) fail(path_, fmt::format("cannot write the output file: {}", std::strerror(errno)));
  if (keep_mode_) {
    // The replaced file's owner (where allowed) and mode: a file kept private stays private.
    // (Another user's file, which only root may give back, becomes ours.)
    (void)::fchown(fd_, static_cast<uid_t>(uid_), static_cast<gid_t>(gid_));
    (void)::fchmod(fd_, static_cast<mode_t>(mode_));
  }
}

OutputFile::~OutputFile() {
  if (fd_ > 1) ::close(fd_);
  if (!committed_ && !tmp_.empty()) ::unlink(tmp_.c_str());
}

void OutputFile::write(std::string_view data) {
  if (committed_) fail(path_, "write after commit");
  if (buffer_.size() + data.size() > kBufferSize) flush();
  if (data.size() >= kBufferSize) {
    buffer_.assign(data);
    flush();
    return;
  }
  buffer_.append(data);
}

void OutputFile::flush() {
  std::size_t done = 0;
  while (done < buffer_.size()) {
    const ssize_t n = ::write(fd_, buffer_.data() + done, buffer_.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail(path_, fmt::format("writing the output file failed: {}", std::strerror(errno)));
    }
    done += static_cast<std::size_t>(n);
  }
  buffer_.clear();
}

void OutputFile::commit() {
  if (committed_) fail(path_, "committed twice");
  flush();
  if (fd_ == 1 || stream_) {
    committed_ = true;
    return;
  }
  // On a failure below, the destructor removes the temporary file.
  if (::fsync(fd_) != 0) fail(path_, fmt::format("cannot sync the output file: {}", std::strerror(errno)));
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail(path_, fmt::format("cannot close the output file: {}", std::strerror(errno)));
  if (::rename(tmp_.c_str(), target_.c_str()) != 0)
    fail(path_, fmt::format("cannot replace the output file: {}", std::strerror(errno)));
  committed_ = true;
  // The rename is durable once the directory is synced.
  const std::filesystem::path parent = std::filesystem::path(target_).parent_path();
  const int dfd = ::open(parent.empty() ? "." : parent.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

void write_file_atomically(const std::string& path, const std::string& content) {
  OutputFile out(path);
  out.write(content);
  out.commit();
}

}  // namespace dhik::io
