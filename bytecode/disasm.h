// The disassembler: a Program as stable text for people and golden tests.
// Sections: header, files, variables, constants, skills, blocks (kind, label,
// position, binding, priority, continuation), then the code region by region
// with offsets, mnemonics from the opcode table and decoded operands
// (constants by value, variables by name, call sites as
// `s3 goahead(d=0.3) @3:1`, jump targets as labels). Robust on any Program:
// what cannot be decoded is printed as `?`.
#pragma once

#include <string>

#include "bytecode/program.h"

namespace ilmr {

std::string Disassemble(const Program& program);

}  // namespace ilmr
