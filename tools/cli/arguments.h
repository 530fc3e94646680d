#pragma once
// Strict command-line parsing: every flag is known, every value is checked, and a mistake
// becomes a UsageError whose message names the flag, what it got and what it expected.

#include <stdexcept>
#include <string>
#include <vector>

namespace largesteps::tools {

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class ArgumentList {
 public:
  ArgumentList(std::string command, std::vector<std::string> arguments);

  bool done() const { return next_ >= arguments_.size(); }
  // The next argument (a flag or a positional value).
  std::string take();
  // The value after `flag`; a UsageError when there is none.
  std::string value(const std::string& flag);
  int wholeNumber(const std::string& flag, int minimum, int maximum);
  double number(const std::string& flag, double minimum, double maximum);

  [[noreturn]] void fail(const std::string& message) const;

 private:
  std::string command_;
  std::vector<std::string> arguments_;
  std::size_t next_ = 0;
};

}  // namespace largesteps::tools
