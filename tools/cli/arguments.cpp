#include "arguments.h"

#include <charconv>
#include <cmath>
#include <sstream>

namespace largesteps::tools {

ArgumentList::ArgumentList(std::string command, std::vector<std::string> arguments)
    : command_(std::move(command)), arguments_(std::move(arguments)) {}

std::string ArgumentList::take() { return arguments_.at(next_++); }

void ArgumentList::fail(const std::string& message) const {
  throw UsageError("largesteps " + command_ + ": " + message);
}

std::string ArgumentList::value(const std::string& flag) {
  if (done()) fail(flag + " needs a value");
  return take();
}

int ArgumentList::wholeNumber(const std::string& flag, int minimum, int maximum) {
  const std::string text = value(flag);
  int result = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), result);
  if (error != std::errc() || end != text.data() + text.size() || result < minimum ||
      result > maximum) {
    std::ostringstream message;
    message << flag << " expects a whole number from " << minimum << " to " << maximum
            << ", got '" << text << "'";
    fail(message.str());
  }
  return result;
}

double ArgumentList::number(const std::string& flag, double minimum, double maximum) {
  const std::string text = value(flag);
  double result = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), result);
  if (error != std::errc() || end != text.data() + text.size() || !std::isfinite(result) ||
      result < minimum || result > maximum) {
    std::ostringstream message;
    message << flag << " expects a number from " << minimum << " to " << maximum << ", got '"
            << text << "'";
    fail(message.str());
  }
  return result;
}

}  // namespace largesteps::tools
