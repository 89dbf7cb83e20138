# Tests of bytecode/: opcode table, lowering shapes, images, the verifier
# (including 10,000 mutated images), the disassembler's golden files.
ilmr_add_test_suite(bytecode ilmr_bytecode)
