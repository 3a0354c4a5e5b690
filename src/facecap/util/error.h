#pragma once

// facecap's own error type (DESIGN.md, Conventions): bad input is reported as an exception that
// says what is wrong, where (file, camera, frame, field) and what to do. The CLI prints
// message() on one line and maps kind() to an exit code.

#include <stdexcept>
#include <string>

namespace facecap {

enum class ErrorKind {
  kBadInput,  // The user's data or files are wrong: exit code 3.
  kFailure,   // Something failed while running (I/O, a solver): exit code 1.
};

class Error : public std::runtime_error {
 public:
  // where: "rig.yaml: camera 'cam1': field 'K'"; what: "fx must be > 0 (got -3)";
  // hint: what the user can do about it, may be empty.
  Error(ErrorKind kind, std::string where, std::string what, std::string hint = "");

  ErrorKind kind() const { return kind_; }
  const std::string& where() const { return where_; }
  const std::string& what_wrong() const { return what_; }
  const std::string& hint() const { return hint_; }

 private:
  ErrorKind kind_;
  std::string where_;
  std::string what_;
  std::string hint_;
};

// Shorthands for the two kinds.
Error BadInput(std::string where, std::string what, std::string hint = "");
Error Failure(std::string where, std::string what, std::string hint = "");

}  // namespace facecap
