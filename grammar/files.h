// The files of a folder, for the loaders that read one (skill libraries,
// the language server's workspace, ilmr-mcp's resources, --record).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "grammar/result.h"

namespace ilmr {

// The regular files of `dir` whose extension is `ext` (".ilmr"; empty: any),
// as `dir/name` paths, sorted; an error text when the folder cannot be read.
// A failed allocation is std::bad_alloc out of here: this does not use
// std::filesystem::directory_iterator, whose error_code forms are noexcept
// in libstdc++, so an allocation failing inside one ends the process with
// std::terminate (BAD-INPUTS T-11, found by tests/oom).
Result<std::vector<std::string>> FilesIn(const std::string& dir, std::string_view ext = {});

}  // namespace ilmr
