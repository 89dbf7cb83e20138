// `file://` URIs and paths, as LSP clients send them: percent-decoding (VS
// Code writes `file:///home/a%20b/x.ilmr`) and the reverse for locations the
// server sends back. A URI of another scheme (`untitled:`) has no path.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace ilmr::lsp {

// The local path of a `file:` URI, or nullopt for other schemes.
std::optional<std::string> UriToPath(std::string_view uri);
// `file://` + the absolute path, percent-encoded where RFC 3986 asks.
std::string PathToUri(std::string_view path);

}  // namespace ilmr::lsp
