// Output files put in place atomically (a temporary file, then a rename) and durably (fsync of the
// file before the rename and of the directory after).
#include <fcntl.h>
#include <fmt/format.h>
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

}  // namespace

OutputFile::OutputFile(std::string path) : path_(path.empty() ? std::string("-") : std::move(path)) {
  buffer_.reserve(kBufferSize);
  if (path_ == "-") {
    fd_ = 1;
    return;
  }
  tmp_ = fmt::format("{}.tmp{}", path_, static_cast<long>(::getpid()));
  fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) fail(path_, fmt::format("cannot write the output file: {}", std::strerror(errno)));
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
  if (fd_ == 1) {
    committed_ = true;
    return;
  }
  // On a failure below, the destructor removes the temporary file.
  if (::fsync(fd_) != 0) fail(path_, fmt::format("cannot sync the output file: {}", std::strerror(errno)));
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail(path_, fmt::format("cannot close the output file: {}", std::strerror(errno)));
  if (::rename(tmp_.c_str(), path_.c_str()) != 0)
    fail(path_, fmt::format("cannot replace the output file: {}", std::strerror(errno)));
  committed_ = true;
  // The rename is durable once the directory is synced.
  const std::filesystem::path parent = std::filesystem::path(path_).parent_path();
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
