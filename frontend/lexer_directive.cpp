// Reading of directive comments (see lexer_directive.h).
#include "frontend/lexer_directive.h"

#include <cctype>

#include "grammar/ascii.h"
#include "grammar/source.h"

namespace ilmr {

std::string LeadingDirective(std::string_view text, std::string_view key) {
  text = SkipByteOrderMark(text);
  while (!text.empty()) {
    size_t nl = text.find_first_of("\r\n");
    std::string_view line = text.substr(0, nl);
    text = nl == std::string_view::npos ? std::string_view()
                                        : text.substr(nl + LineEndLength(text, nl));
    size_t i = line.find_first_not_of(" \t\r");
    if (i == std::string_view::npos) continue;
    if (line.substr(i, 2) != "//") break;
    std::string body;
    for (char c : line.substr(i + 2)) body += AsciiLower(c);
    size_t b = body.find_first_not_of(" \t");
    if (b == std::string::npos || body.compare(b, key.size(), key) != 0 ||
        body.compare(b + key.size(), 1, ":") != 0)
      continue;
    std::string value = body.substr(b + key.size() + 1);
    size_t vb = value.find_first_not_of(" \t\r");
    size_t ve = value.find_last_not_of(" \t\r");
    if (vb != std::string::npos) return value.substr(vb, ve - vb + 1);
  }
  return "";
}

}  // namespace ilmr
