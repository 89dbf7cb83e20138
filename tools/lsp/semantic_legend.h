// The semantic-token legend the server announces at initialize: one X-macro
// list of token types and one of modifiers, so the enum the encoder uses and
// the legend's strings cannot drift apart.
#pragma once

#include <string>
#include <vector>

namespace ilmr::lsp {

// clang-format off
#define ILMR_SEMANTIC_TYPES(X)  \
  X(Keyword, "keyword")         \
  X(Function, "function")       \
  X(Method, "method")           \
  X(Variable, "variable")       \
  X(Parameter, "parameter")     \
  X(EnumMember, "enumMember")   \
  X(Property, "property")       \
  X(Number, "number")           \
  X(Comment, "comment")         \
  X(Operator, "operator")       \
  X(String, "string")           \
  X(Type, "type")               \
  X(Macro, "macro")
// clang-format on

#define ILMR_SEMANTIC_MODIFIERS(X) \
  X(Declaration, "declaration") X(DefaultLibrary, "defaultLibrary") X(Readonly, "readonly")

enum class TokenType : int {
#define ILMR_X(id, name) id,
  ILMR_SEMANTIC_TYPES(ILMR_X)
#undef ILMR_X
};

enum TokenModifier : int {
#define ILMR_X(id, name) k##id##Bit,
  ILMR_SEMANTIC_MODIFIERS(ILMR_X)
#undef ILMR_X
};

inline std::vector<std::string> SemanticTokenTypes() {
  return {
#define ILMR_X(id, name) name,
      ILMR_SEMANTIC_TYPES(ILMR_X)
#undef ILMR_X
  };
}

inline std::vector<std::string> SemanticTokenModifiers() {
  return {
#define ILMR_X(id, name) name,
      ILMR_SEMANTIC_MODIFIERS(ILMR_X)
#undef ILMR_X
  };
}

}  // namespace ilmr::lsp
