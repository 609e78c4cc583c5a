#include "planemap/common/status.hpp"

namespace planemap {

const char* toString(StatusCode code) {
  switch (code) {
    case StatusCode::kOk: return "ok";
    case StatusCode::kInvalidArgument: return "invalid_argument";
    case StatusCode::kNotFound: return "not_found";
    case StatusCode::kIoError: return "io_error";
    case StatusCode::kBadFormat: return "bad_format";
    case StatusCode::kUnsupportedVersion: return "unsupported_version";
    case StatusCode::kChecksumFailed: return "checksum_failed";
    case StatusCode::kMissingData: return "missing_data";
    case StatusCode::kBadShape: return "bad_shape";
    case StatusCode::kOutOfRange: return "out_of_range";
    case StatusCode::kNonFinite: return "non_finite";
    case StatusCode::kEmptyInput: return "empty_input";
    case StatusCode::kInternal: return "internal";
  }
  return "unknown";
}

std::string Status::toString() const {
  if (ok()) return "ok";
  return std::string(planemap::toString(code_)) + ": " + message_;
}

}  // namespace planemap
