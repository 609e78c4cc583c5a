// Whole-file helpers of the map I/O (see map_bytes.hpp): key files, signing and the trusted
// load read whole files, and every writer of a whole file replaces it atomically here.
#include "map_bytes.hpp"
#include "planemap/common/file_write.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

namespace planemap::detail {

Status readWholeFile(const std::string& path, long max_bytes, const char* limit, std::string* bytes) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    return Status(err == ENOENT ? StatusCode::kNotFound : StatusCode::kIoError,
                  path + ": cannot open (" + std::strerror(err) + ")");
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return Status(StatusCode::kIoError, path + ": not a regular file");
  }
  if (st.st_size > max_bytes) {
    ::close(fd);
    return Status(StatusCode::kOutOfRange, path + ": " + std::to_string(st.st_size) + " bytes, above the limit of " +
                                               std::to_string(max_bytes) + " (" + limit + ")");
  }
  std::string out(static_cast<std::size_t>(st.st_size), '\0');
  std::size_t got = 0;
  while (got < out.size()) {
    const ssize_t n = ::read(fd, out.data() + got, out.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    got += static_cast<std::size_t>(n);
  }
  ::close(fd);
  if (got != out.size()) return Status(StatusCode::kIoError, path + ": read " + std::to_string(got) + " of " +
                                                                 std::to_string(out.size()) + " bytes (the file changed while read)");
  *bytes = std::move(out);
  return Status::Ok();
}

}  // namespace planemap::detail

namespace planemap {

Status writeFileAtomically(const std::string& path, const std::string& bytes, mode_t mode, bool overwrite) {
  const std::string tmp = path + ".tmp" + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, mode);
  if (fd < 0) return Status(StatusCode::kIoError, "cannot write '" + path + "': " + std::strerror(errno));
  bool ok = ::fchmod(fd, mode) == 0;  // exactly `mode`, whatever the umask
  std::size_t put = 0;
  while (ok && put < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + put, bytes.size() - put);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) ok = false;
    else put += static_cast<std::size_t>(n);
  }
  ok = ok && ::fsync(fd) == 0;
  ok = (::close(fd) == 0) && ok;
  if (!ok) {
    ::unlink(tmp.c_str());
    return Status(StatusCode::kIoError, "cannot write '" + path + "' (disk full or not writable)");
  }
  if (overwrite) {
    if (::rename(tmp.c_str(), path.c_str()) != 0) {
      const int err = errno;
      ::unlink(tmp.c_str());
      return Status(StatusCode::kIoError, "cannot move the new file into place at '" + path + "': " + std::strerror(err));
    }
  } else {
    const int linked = ::link(tmp.c_str(), path.c_str());
    const int err = errno;
    ::unlink(tmp.c_str());
    if (linked != 0) {
      return Status(err == EEXIST ? StatusCode::kInvalidArgument : StatusCode::kIoError,
                    err == EEXIST ? path + " exists; it is not replaced (pass --force to replace it)"
                                  : "cannot write '" + path + "': " + std::strerror(err));
    }
  }
  return Status::Ok();
}

}  // namespace planemap
