#pragma once
// Output files are written under a temporary name and renamed, so a reader never sees a
// half-written picture, export or report (internal to the compiler library).
#include <string>

#include "planemap/common/file_write.hpp"
#include "planemap/common/status.hpp"

namespace cv {
class Mat;
}

namespace planemap::compiler {

using planemap::writeFileAtomically;  // bytes: planemap/common/file_write.hpp

/// Writes `image` as PNG to `path` atomically.
Status writePngAtomically(const std::string& path, const cv::Mat& image);

}  // namespace planemap::compiler
