#include "ibl/error.h"

namespace ibl {

const char* error_code_name(ErrorCode code) {
  switch (code) {
    case ErrorCode::kOk: return "ok";
    case ErrorCode::kInvalidArgument: return "invalid argument";
    case ErrorCode::kFileNotFound: return "file not found";
    case ErrorCode::kFileUnreadable: return "file unreadable";
    case ErrorCode::kNotAnImage: return "not an image";
    case ErrorCode::kTruncated: return "truncated or corrupt";
    case ErrorCode::kBadSize: return "bad size";
    case ErrorCode::kTooLarge: return "too large";
    case ErrorCode::kNonFinite: return "non-finite pixels";
    case ErrorCode::kWriteFailed: return "write failed";
    case ErrorCode::kFileExists: return "file exists";
    case ErrorCode::kCancelled: return "cancelled";
    case ErrorCode::kInternal: return "internal error";
  }
  return "unknown error";
}

}  // namespace ibl
