// ilmrc's compile and disasm subcommands (program images, .ilmrb).
#pragma once

#include <string>

#include "tools/ilmrc_driver.h"

namespace ilmr::tools {

int RunCompile(const DriverOptions& opts, const std::string& file, std::string out);
int RunDisasm(const std::string& image);

}  // namespace ilmr::tools
