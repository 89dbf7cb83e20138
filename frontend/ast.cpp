// Small helpers on AST nodes.
#include "frontend/ast.h"

namespace ilmr {

std::string_view BinOpSpelling(BinOp op) {
  return NameIn(kBinOpSpellings, op);
}

bool IsComparison(BinOp op) {
  return op >= BinOp::Lt;
}

}  // namespace ilmr
