#include "file_output.hpp"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <vector>

namespace planemap::compiler {

Status writePngAtomically(const std::string& path, const cv::Mat& image) {
  std::vector<unsigned char> png;
  try {
    if (!cv::imencode(".png", image, png)) return Status(StatusCode::kIoError, "cannot write '" + path + "': PNG encoding failed");
  } catch (const cv::Exception& e) {
    return Status(StatusCode::kIoError, "cannot write '" + path + "': " + e.what());
  }
  return writeFileAtomically(path, std::string(png.begin(), png.end()));
}

}  // namespace planemap::compiler
