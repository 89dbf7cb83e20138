# Tests of the lexer, the parser, the AST dump, grammar/ilmr.ebnf and the
# grammar examples (grammar/examples/valid and invalid/parse_*).
ilmr_add_test_suite(parser ilmr_syntax)
