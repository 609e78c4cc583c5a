#include "planemap/common/status.hpp"
#include "planemap/common/one_line.hpp"

#include <cstdio>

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
    case StatusCode::kNotSigned: return "not_signed";
    case StatusCode::kUntrustedKey: return "untrusted_key";
    case StatusCode::kSignatureMismatch: return "signature_mismatch";
    case StatusCode::kInternal: return "internal";
  }
  return "unknown";
}

std::string Status::toString() const {
  if (ok()) return "ok";
  return std::string(planemap::toString(code_)) + ": " + message_;
}

std::string oneLine(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\x%02x", c);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out;
}

}  // namespace planemap
