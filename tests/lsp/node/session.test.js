// ilmr-lsp driven by a real LSP client (vscode-languageserver-protocol) under
// node:test: one editing session from initialize to exit, as issue 12 lists
// it, plus the bad-input cases a client can cause. Run by ctest (lsp_client).
'use strict';
const test = require('node:test');
const assert = require('node:assert/strict');
const fs = require('node:fs');
const path = require('node:path');
const { rpc, Session, makeWorkspace, uriOf, applyEdits } = require('./lsp_client');

const SKILL = '// Patrol: drive back and forth `d` metres.\nPatrol(d):\ngoahead(d)\ngoahead(-d)\n';
const TASK = [
  '// robot: moro',             // 0
  'speed(0.7)',                 // 1  fine on moro (0.8 m/s), too fast on diffdrive (0.5)
  'goahed(2)',                  // 2  did-you-mean goahead
  'turn(d=90, c=2)',            // 3  curvature beyond moro's 1.333, fine on diffdrive (5)
  'door = sensor(scanner,door,left)',  // 4
  'wait(door)',                 // 5
  'Patrol(1, 2)',               // 6  one argument too many; note at the skill's header
  'gotoxy(door)',               // 7
  '',
].join('\n');

const CAPS = {
  general: { positionEncodings: ['utf-16'] },
  textDocument: {
    completion: { completionItem: { snippetSupport: true } },
    documentSymbol: { hierarchicalDocumentSymbolSupport: true },
    publishDiagnostics: { relatedInformation: true },
  },
  workspace: { didChangeWatchedFiles: { dynamicRegistration: true } },
};

function codes(p) { return p.diagnostics.map((d) => d.code).sort(); }
function byCode(p, code) { return p.diagnostics.find((d) => d.code === code); }

test('an editing session from initialize to exit', { timeout: 60000 }, async (t) => {
  const root = makeWorkspace({ 'skills/patrol.ilmr': SKILL, 'task.ilmr': TASK });
  const taskUri = uriOf(path.join(root, 'task.ilmr'));
  const skillUri = uriOf(path.join(root, 'skills/patrol.ilmr'));
  const s = new Session();
  const init = await s.initialize(root, CAPS, { skillFolders: ['skills'] });
  const caps = init.capabilities;
  assert.equal(caps.positionEncoding, 'utf-16');
  assert.equal(caps.textDocumentSync.change, rpc.TextDocumentSyncKind.Incremental);
  assert.ok(caps.diagnosticProvider && caps.hoverProvider && caps.definitionProvider);
  assert.equal(init.serverInfo.name, 'ilmr-lsp');

  let text = TASK;
  await s.open(taskUri, text);

  await t.test('diagnostics with registry ids, ranges and related locations', async () => {
    const p = await s.waitDiagnostics(taskUri);
    assert.equal(p.version, 1);
    assert.deepEqual(codes(p), ['CheckCurvatureAboveMax', 'CheckSkillArgCount', 'CheckUnknownCommand']);
    const unknown = byCode(p, 'CheckUnknownCommand');
    assert.deepEqual(unknown.range, { start: { line: 2, character: 0 }, end: { line: 2, character: 6 } });
    assert.equal(unknown.severity, rpc.DiagnosticSeverity.Error);
    assert.equal(unknown.source, 'ilmr');
    assert.match(unknown.message, /did you mean `goahead`\?/);
    const curv = byCode(p, 'CheckCurvatureAboveMax');
    assert.deepEqual(curv.range, { start: { line: 3, character: 13 }, end: { line: 3, character: 14 } });
    const count = byCode(p, 'CheckSkillArgCount');
    assert.equal(count.relatedInformation.length, 1);
    assert.equal(count.relatedInformation[0].location.uri, skillUri);
    assert.deepEqual(count.relatedInformation[0].location.range.start, { line: 1, character: 0 });
  });

  await t.test('pull diagnostics give the same items, then `unchanged`', async () => {
    const r = await s.request(rpc.DocumentDiagnosticRequest.type, { textDocument: { uri: taskUri } });
    assert.equal(r.kind, 'full');
    assert.deepEqual(r.items.map((d) => d.code).sort(), codes(s.diagnostics.get(taskUri)));
    const again = await s.request(rpc.DocumentDiagnosticRequest.type,
      { textDocument: { uri: taskUri }, previousResultId: r.resultId });
    assert.equal(again.kind, 'unchanged');
  });

  await t.test('code actions from fix-its: did-you-mean and the robot limit', async () => {
    const p = s.diagnostics.get(taskUri);
    const actions = await s.request(rpc.CodeActionRequest.type, {
      textDocument: { uri: taskUri },
      range: { start: { line: 2, character: 0 }, end: { line: 3, character: 15 } },
      context: { diagnostics: p.diagnostics },
    });
    const titles = actions.map((a) => a.title).sort();
    assert.deepEqual(titles, ['Change `2` to `1.333`, the robot\'s limit', 'Replace `goahed` with `goahead`']);
    for (const a of actions) {
      assert.equal(a.kind, rpc.CodeActionKind.QuickFix);
      assert.equal(a.diagnostics.length, 1);
    }
    // Apply both edits as incremental changes, as an editor does.
    const edits = actions.flatMap((a) => a.edit.changes[taskUri]);
    let version = 2;
    for (const e of edits) {
      text = applyEdits(text, [e]);
      await s.change(taskUri, version++, [{ range: e.range, text: e.newText }]);
    }
    assert.match(text, /^goahead\(2\)$/m);
    assert.match(text, /^turn\(d=90, c=1\.333\)$/m);
    const fixed = await s.waitDiagnostics(taskUri, (d) => d.version === version - 1);
    assert.deepEqual(codes(fixed), ['CheckSkillArgCount']);
  });

  await t.test('full-text sync too', async () => {
    text = text.replace('Patrol(1, 2)', 'Patrol(1)');
    await s.change(taskUri, 10, [{ text }]);
    const clean = await s.waitDiagnostics(taskUri, (d) => d.version === 10);
    assert.deepEqual(clean.diagnostics, []);
  });

  await t.test('hover: command help with units and the robot\'s range; variable; skill', async () => {
    const cmd = await s.request(rpc.HoverRequest.type, { textDocument: { uri: taskUri }, position: { line: 1, character: 2 } });
    assert.equal(cmd.contents.kind, 'markdown');
    assert.match(cmd.contents.value, /\*\*speed\*\*/);
    assert.match(cmd.contents.value, /m\/s/);
    assert.match(cmd.contents.value, /range on `moro`: -0\.8…0\.8 m\/s/);
    const v = await s.request(rpc.HoverRequest.type, { textDocument: { uri: taskUri }, position: { line: 5, character: 6 } });
    assert.match(v.contents.value, /\*\*variable\*\* `door`/);
    assert.match(v.contents.value, /bound at line 5 by `sensor`/);
    const sk = await s.request(rpc.HoverRequest.type, { textDocument: { uri: taskUri }, position: { line: 6, character: 2 } });
    assert.match(sk.contents.value, /\*\*skill\*\* `Patrol\(d\):`/);
    assert.match(sk.contents.value, /patrol\.ilmr/);
    assert.match(sk.contents.value, /drive back and forth/);
  });

  await t.test('completion: snippets, parameter words, variables, skills', async () => {
    text += 'fol\n';
    await s.change(taskUri, 11, [{ text }]);
    const items = await s.request(rpc.CompletionRequest.type, { textDocument: { uri: taskUri }, position: { line: 8, character: 3 } });
    const fw = items.find((i) => i.label === 'followwall');
    assert.ok(fw, 'followwall offered');
    assert.equal(fw.insertTextFormat, rpc.InsertTextFormat.Snippet);
    assert.equal(fw.insertText, 'followwall(${1|left,right,middle|})');
    assert.ok(items.some((i) => i.label === 'Patrol' && i.kind === rpc.CompletionItemKind.Module));
    assert.ok(items.some((i) => i.label === 'while' && i.kind === rpc.CompletionItemKind.Keyword));
    assert.ok(items.some((i) => i.label === 'door' && i.kind === rpc.CompletionItemKind.Variable));
    text = text.replace(/fol\n$/, 'turn(\n');
    await s.change(taskUri, 12, [{ text }]);
    const args = await s.request(rpc.CompletionRequest.type, { textDocument: { uri: taskUri }, position: { line: 8, character: 5 } });
    const labels = args.map((i) => i.label);
    for (const w of ['left', 'right', 'd=', 'c=', 'door']) assert.ok(labels.includes(w), `${w} in ${labels}`);
  });

  await t.test('signature help follows the argument', async () => {
    text = text.replace(/turn\(\n$/, 'turn(d=90, \n');
    await s.change(taskUri, 13, [{ text }]);
    const h = await s.request(rpc.SignatureHelpRequest.type, { textDocument: { uri: taskUri }, position: { line: 8, character: 11 } });
    const sig = h.signatures[h.activeSignature];
    assert.equal(sig.label, 'turn(d=angle, c=curvature)');
    assert.equal(h.activeParameter, 1);
    text = text.replace(/turn\(d=90, \n$/, '');
    await s.change(taskUri, 14, [{ text }]);
  });

  await t.test('go to a skill\'s definition in another file; references', async () => {
    const def = await s.request(rpc.DefinitionRequest.type, { textDocument: { uri: taskUri }, position: { line: 6, character: 3 } });
    assert.equal(def.uri, skillUri);
    assert.deepEqual(def.range, { start: { line: 1, character: 0 }, end: { line: 1, character: 6 } });
    const vdef = await s.request(rpc.DefinitionRequest.type, { textDocument: { uri: taskUri }, position: { line: 7, character: 8 } });
    assert.deepEqual(vdef.range.start, { line: 4, character: 0 });
    const refs = await s.request(rpc.ReferencesRequest.type, {
      textDocument: { uri: taskUri }, position: { line: 6, character: 3 }, context: { includeDeclaration: true } });
    assert.deepEqual(refs.map((r) => `${r.uri === skillUri ? 'skill' : 'task'}:${r.range.start.line}`).sort(),
      ['skill:1', 'task:6']);
  });

  await t.test('rename a variable', async () => {
    const prep = await s.request(rpc.PrepareRenameRequest.type, { textDocument: { uri: taskUri }, position: { line: 4, character: 1 } });
    assert.equal(prep.placeholder, 'door');
    const edit = await s.request(rpc.RenameRequest.type, {
      textDocument: { uri: taskUri }, position: { line: 4, character: 1 }, newName: 'exit_door' });
    const edits = edit.changes[taskUri];
    assert.deepEqual(edits.map((e) => e.range.start.line).sort(), [4, 5, 7]);
    await assert.rejects(s.request(rpc.RenameRequest.type, {
      textDocument: { uri: taskUri }, position: { line: 4, character: 1 }, newName: 'while' }), /reserved/);
  });

  await t.test('symbols, folding, semantic tokens', async () => {
    const withLoop = text + '\nn = 0\nloop = while(n < 3)\n  n = n + 1\nendwhile\n';
    await s.change(taskUri, 15, [{ text: withLoop }]);
    const syms = await s.request(rpc.DocumentSymbolRequest.type, { textDocument: { uri: taskUri } });
    assert.deepEqual(syms.map((x) => x.name), ['block 1', 'block 2']);
    assert.ok(syms[1].children.some((c) => c.name === 'loop = while(n < 3)'));
    const folds = await s.request(rpc.FoldingRangeRequest.type, { textDocument: { uri: taskUri } });
    assert.ok(folds.some((f) => f.startLine === 10 && f.endLine === 12), JSON.stringify(folds));
    const toks = await s.request(rpc.SemanticTokensRequest.type, { textDocument: { uri: taskUri } });
    assert.equal(toks.data.length % 5, 0);
    const legend = init.capabilities.semanticTokensProvider.legend.tokenTypes;
    // The first token is the directive comment, the second `speed`.
    assert.equal(legend[toks.data[3]], 'comment');
    assert.deepEqual(toks.data.slice(5, 9), [1, 0, 5, legend.indexOf('function')]);
    await s.change(taskUri, 16, [{ text }]);
  });

  await t.test('changing the robot directive changes the range diagnostics', async () => {
    const before = await s.waitDiagnostics(taskUri, (d) => d.version === 16);
    assert.deepEqual(before.diagnostics, []);
    await s.change(taskUri, 17, [{ range: { start: { line: 0, character: 10 }, end: { line: 0, character: 14 } }, text: 'diffdrive' }]);
    const after = await s.waitDiagnostics(taskUri, (d) => d.version === 17);
    // diffdrive: 0.5 m/s; the 1.333 curvature is fine there (limit 5).
    assert.deepEqual(codes(after), ['CheckSpeedAboveMax']);
    assert.match(byCode(after, 'CheckSpeedAboveMax').message, /±0\.5 m\/s/);
  });

  await t.test('a skill file changed on disk re-checks its callers', async () => {
    fs.writeFileSync(path.join(root, 'skills/patrol.ilmr'), 'Patrol(d, e):\ngoahead(d)\n');
    await s.notify(rpc.DidChangeWatchedFilesNotification.type,
      { changes: [{ uri: skillUri, type: rpc.FileChangeType.Changed }] });
    const p = await s.waitDiagnostics(taskUri, (d) => d.diagnostics.some((x) => x.code === 'CheckSkillArgCount'));
    assert.match(byCode(p, 'CheckSkillArgCount').message, /takes 2 arguments, found 1/);
    assert.ok(s.serverRequests.some((r) => r.method === 'client/registerCapability'));
  });

  await t.test('shutdown, then requests are refused, exit ends with 0', async () => {
    await s.request(rpc.ShutdownRequest.type, undefined);
    await assert.rejects(s.request(rpc.HoverRequest.type, { textDocument: { uri: taskUri }, position: { line: 0, character: 0 } }),
      (e) => e.code === rpc.ErrorCodes.InvalidRequest);
    await s.notify(rpc.ExitNotification.type, undefined);
    assert.equal(await s.exited, 0);
  });
});

test('UTF-8 positions when the client offers them; UTF-16 otherwise', { timeout: 30000 }, async () => {
  // 🤖 is 4 bytes in UTF-8 and 2 code units in UTF-16; the lexer's error
  // covers the whole character.
  const text = '// Größe: 🤖\ngoahead(1) 🤖@x\n';
  for (const [offer, want, end] of [[['utf-8', 'utf-16'], 'utf-8', 15], [['utf-16'], 'utf-16', 13]]) {
    const root = makeWorkspace({ 't.ilmr': text });
    const uri = uriOf(path.join(root, 't.ilmr'));
    const s = new Session();
    const init = await s.initialize(root, { general: { positionEncodings: offer } });
    assert.equal(init.capabilities.positionEncoding, want);
    await s.open(uri, text);
    const p = await s.waitDiagnostics(uri);
    assert.equal(p.diagnostics.length, 1, JSON.stringify(p));
    assert.equal(p.diagnostics[0].code, 'LexUnexpectedChar');
    assert.deepEqual(p.diagnostics[0].range.start, { line: 1, character: 11 });
    assert.equal(p.diagnostics[0].range.end.character, end);
    // A hover after the emoji lands on the same word in either encoding.
    const h = await s.request(rpc.HoverRequest.type, { textDocument: { uri }, position: { line: 1, character: 2 } });
    assert.match(h.contents.value, /\*\*goahead\*\*/);
    assert.equal(await s.close(), 0);
  }
});

test('pull-only clients get no pushes', { timeout: 30000 }, async () => {
  const root = makeWorkspace({ 't.ilmr': 'speed(9)\n' });
  const uri = uriOf(path.join(root, 't.ilmr'));
  const s = new Session();
  await s.initialize(root, { textDocument: { diagnostic: { dynamicRegistration: false } } });
  await s.open(uri, 'speed(9)\n');
  const r = await s.request(rpc.DocumentDiagnosticRequest.type, { textDocument: { uri } });
  assert.deepEqual(r.items.map((d) => d.code), ['CheckSpeedAboveMax']);
  assert.equal(s.diagnostics.size, 0);
  assert.equal(await s.close(), 0);
});
