#pragma once
// The subcommands of the largesteps program. Each returns the process exit status and throws
// UsageError for bad arguments (main prints it and exits with status 2).

#include <string>
#include <vector>

namespace largesteps::tools {

int runCommand(const std::vector<std::string>& arguments);
int benchCommand(const std::vector<std::string>& arguments);
int toleranceCommand(const std::vector<std::string>& arguments);
int profileCommand(const std::vector<std::string>& arguments);
int budgetCommand(const std::vector<std::string>& arguments);

}  // namespace largesteps::tools
