#include "file_output.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <fcntl.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

namespace planemap::compiler {
namespace {

/// fsync, then rename: a crash after the rename must not leave an empty file at `path`.
Status moveIntoPlace(const std::string& tmp, const std::string& path) {
  std::error_code ec;
  const int fd = ::open(tmp.c_str(), O_RDONLY | O_CLOEXEC);
  const bool synced = fd >= 0 && ::fsync(fd) == 0;
  if (fd >= 0) ::close(fd);
  if (!synced) {
    std::filesystem::remove(tmp, ec);
    return Status(StatusCode::kIoError, "cannot write '" + path + "': fsync failed");
  }
  std::filesystem::rename(tmp, path, ec);
  if (!ec) return Status::Ok();
  std::filesystem::remove(tmp, ec);
  return Status(StatusCode::kIoError, "cannot write '" + path + "'");
}

}  // namespace

Status writeFileAtomically(const std::string& path, const std::string& bytes) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return Status(StatusCode::kIoError, "cannot write '" + path + "'");
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out.good()) {
      out.close();
      std::error_code ec;
      std::filesystem::remove(tmp, ec);
      return Status(StatusCode::kIoError, "cannot write '" + path + "'");
    }
  }
  return moveIntoPlace(tmp, path);
}

Status writePngAtomically(const std::string& path, const cv::Mat& image) {
  const std::string tmp = path + ".tmp.png";
  if (!cv::imwrite(tmp, image)) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    return Status(StatusCode::kIoError, "cannot write '" + path + "'");
  }
  return moveIntoPlace(tmp, path);
}

}  // namespace planemap::compiler
