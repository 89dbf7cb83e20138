// Directive comments: `// robot: NAME` and `// world: NAME` among the leading
// comment lines of a task name the robot model and world it is written for.
// The one reader every tool uses (ilmrc, ilmr-run, the compile helpers).
#pragma once

#include <string>
#include <string_view>

namespace ilmr {

// The value of `// KEY: VALUE` among the comment lines before the first
// statement of `text` (blank lines allowed between them), lowercase and
// trimmed; empty when there is none. The comment must start with `KEY:`, so
// prose such as "// see the robot: ..." is not a directive.
std::string LeadingDirective(std::string_view text, std::string_view key);

}  // namespace ilmr
