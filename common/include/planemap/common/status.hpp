#pragma once
// Expected failures are values: a Status carries a code and a message that names the cause.
// Exceptions (planemap::Error) are thrown only at API edges, never inside the algorithms.
#include <stdexcept>
#include <string>
#include <utility>

namespace planemap {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,     ///< a bad parameter, config value or query
  kNotFound,            ///< a missing file
  kIoError,             ///< a file that cannot be read or written
  kBadFormat,           ///< not the expected file format (not HDF5, wrong tag, bad header)
  kUnsupportedVersion,  ///< a map file of an unknown major version
  kChecksumFailed,      ///< a Fletcher32 checksum that does not match
  kMissingData,         ///< a required dataset, group or attribute is absent
  kBadShape,            ///< a dataset of the wrong rank, extent or dtype
  kOutOfRange,          ///< an index that points outside its table
  kNonFinite,           ///< a NaN or infinite value where a finite one is required
  kEmptyInput,          ///< an input with nothing usable in it
  kNotSigned,           ///< a trusted key is configured and the map carries no signature
  kUntrustedKey,        ///< a map signed by another key than the trusted one
  kSignatureMismatch,   ///< a signed map whose bytes changed after signing
  kInternal,            ///< a bug: reported, never expected
};

/// Short stable name of a code, e.g. "checksum_failed".
const char* toString(StatusCode code);

class Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}
  static Status Ok() { return Status(); }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  /// "code: message", or "ok".
  std::string toString() const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

/// The one exception type of planemap, thrown only at API edges (CLIs, convenience loaders).
class Error : public std::runtime_error {
 public:
  explicit Error(const Status& status) : std::runtime_error(status.message()), status_(status) {}
  const Status& status() const { return status_; }

 private:
  Status status_;
};

}  // namespace planemap
