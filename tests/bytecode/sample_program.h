// A hand-assembled Program that uses every kind of block, call-site
// argument and most opcodes, for the image and verifier tests (which must
// not depend on the parser).
#pragma once

#include "bytecode/program.h"

namespace ilmr::testing {

inline Program SampleProgram() {
  using O = OpCode;
  Program p;
  p.model_fingerprint = 0x1234abcd5678ef00ull;
  p.files = {"sample.ilmr"};
  p.strings = {"main", "block", "while", "if", "turn1", "d=0.3", "goahead", "laser"};
  p.variables = {"turns", "door"};
  p.constants = {0, 4, 1, 0.5};
  auto op = [&](O o, std::initializer_list<uint32_t> args = {}) {
    p.code.push_back(uint32_t(o));
    for (uint32_t a : args) p.code.push_back(a);
  };
  auto block = [&](BlockKind k, uint32_t label, int32_t binding = -1) {
    BlockInfo b;
    b.entry = uint32_t(p.code.size());
    b.kind = k;
    b.label = label;
    b.binding = binding;
    b.pos = {0, uint32_t(p.blocks.size() + 1), 1};
    p.blocks.push_back(b);
  };
  // b0 main: Fork b1; Fork b2; End
  block(BlockKind::Main, 0);
  op(O::Fork, {1});
  op(O::Fork, {2});
  op(O::End);
  p.main_block = 0;
  // b1 plain: Start s0; PushK 0.5; WaitTime; CallSkill turn1 1 -; Fork b3; End
  block(BlockKind::Plain, 1);
  op(O::Start, {0});
  op(O::PushK, {3});
  op(O::WaitTime);
  op(O::PushK, {3});
  op(O::CallSkill, {0, 1, kNone});
  op(O::Fork, {3});
  op(O::End);
  // b2 while bound to turns: Reset; L: LoadV turns.value; PushK 4; Lt; JmpF X;
  //   Fork b4; Join; Jmp L; X: SetDone turns; End
  block(BlockKind::While, 2, 0);
  op(O::Reset, {0});
  const uint32_t head = uint32_t(p.code.size());
  op(O::LoadV, {0, uint32_t(Field::Value)});
  op(O::PushK, {1});
  op(O::Lt);
  op(O::JmpF, {0});
  const uint32_t patch = uint32_t(p.code.size()) - 1;
  op(O::Fork, {4});
  op(O::Join);
  op(O::Jmp, {head});
  p.code[patch] = uint32_t(p.code.size());
  op(O::SetDone, {0});
  op(O::End);
  // b3 if: L: LoadV door.status; PollF L; End
  block(BlockKind::If, 3);
  const uint32_t ifhead = uint32_t(p.code.size());
  op(O::LoadV, {1, uint32_t(Field::Status)});
  op(O::PollF, {ifhead});
  op(O::End);
  // b4 plain (while body): LoadV turns.value; PushK 1; Add; StoreV turns; End
  block(BlockKind::Plain, 1);
  op(O::LoadV, {0, uint32_t(Field::Value)});
  op(O::PushK, {2});
  op(O::Add);
  op(O::StoreV, {0});
  op(O::End);
  // b5 skill turn1(a): Fork b6; End      b6: Start s1; End
  block(BlockKind::Skill, 4);
  op(O::Fork, {6});
  op(O::End);
  block(BlockKind::Plain, 1);
  op(O::Start, {1});
  op(O::End);
  p.skills.push_back({4, 1, 5});
  // Expression of s0's argument: LoadV door.x; PushK 1; Mul; Ret
  const uint32_t expr = uint32_t(p.code.size());
  op(O::LoadV, {1, uint32_t(Field::X)});
  op(O::PushK, {2});
  op(O::Mul);
  op(O::Ret);
  CallSite s0;
  s0.command = CommandId::Goahead;
  s0.text = 5;
  s0.pos = {0, 2, 1};
  s0.binding = 1;
  s0.args.push_back({SiteArg::Kind::Expr, 0, expr, 0});
  p.sites.push_back(s0);
  CallSite s1;
  s1.command = CommandId::Turn;
  s1.form = 0;
  s1.text = 6;
  s1.pos = {0, 9, 3};
  s1.args.push_back({SiteArg::Kind::Local, 0, 0, 0});
  SiteArg c{SiteArg::Kind::Const, 1, 0, 0.5};
  s1.args.push_back(c);
  p.sites.push_back(s1);
  return p;
}

}  // namespace ilmr::testing
