// PLACEHOLDER: replaced by the static checker.
#include "frontend/ast.h"
