#include "facecap/util/error.h"

#include <utility>

namespace facecap {
namespace {

std::string FormatMessage(const std::string& where, const std::string& what,
                          const std::string& hint) {
  std::string message = where.empty() ? what : where + ": " + what;
  if (!hint.empty()) message += " (" + hint + ")";
  return message;
}

}  // namespace

Error::Error(ErrorKind kind, std::string where, std::string what, std::string hint)
    : std::runtime_error(FormatMessage(where, what, hint)),
      kind_(kind),
      where_(std::move(where)),
      what_(std::move(what)),
      hint_(std::move(hint)) {}

Error BadInput(std::string where, std::string what, std::string hint) {
  return Error(ErrorKind::kBadInput, std::move(where), std::move(what), std::move(hint));
}

Error Failure(std::string where, std::string what, std::string hint) {
  return Error(ErrorKind::kFailure, std::move(where), std::move(what), std::move(hint));
}

}  // namespace facecap
