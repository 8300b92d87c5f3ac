#pragma once
// The one user-error type of gapf: anything the user can fix in what they gave us (a missing or
// unreadable input file, a malformed field, a bad option value, a model that is not a detector).
// Every reader of every module throws it; pipeline/main.cpp alone turns it into exit code 2.
// Output failures are OutputError (atomic_file.hpp); anything else is an internal error (exit 3).
//
// The message is composed once from the parts that are known, "<file>:<line>: <field>: <problem>",
// so that every reader reports the same way and a test can check each part.
#include <stdexcept>
#include <string>

namespace gapf {

class InputError : public std::runtime_error {
 public:
  struct Where {
    std::string file;   // the input file, or the option ("--pose"), empty when unknown
    int line = 0;       // 1-based line in `file`; 0 when it has no meaning (JSON, binary)
    std::string field;  // JSON path, SRT key, CSV column, ...; empty when the whole file is bad
  };

  // A message that already names what is wrong (used where there is no file, e.g. option checks).
  explicit InputError(const std::string& problem);
  InputError(const std::string& problem, Where where);

  const std::string& problem() const { return problem_; }
  const std::string& file() const { return where_.file; }
  int line() const { return where_.line; }
  const std::string& field() const { return where_.field; }

  static std::string compose(const std::string& problem, const Where& where);

 private:
  std::string problem_;
  Where where_;
};

}  // namespace gapf
