// ilmr-lsp under bad input, spoken as raw bytes (no client library would
// send these): malformed JSON-RPC, broken framing, unknown methods,
// out-of-range positions, a 10 MB document, an oversized message, requests
// before initialize and after shutdown. Every one gets an error reply or a
// log message; the server answers the next request and exits cleanly.
'use strict';
const test = require('node:test');
const assert = require('node:assert/strict');
const { spawn } = require('node:child_process');
const fs = require('node:fs');
const os = require('node:os');
const path = require('node:path');

const SERVER = process.env.ILMR_LSP;

// The documents' folder: fresh, empty, and removed after the tests.
const DIR = fs.mkdtempSync(path.join(os.tmpdir(), 'ilmr-lsp-robust-'));
test.after(() => fs.rmSync(DIR, { recursive: true, force: true }));
const uriOf = (name) => 'file://' + path.join(DIR, name);

class Raw {
  constructor() {
    this.proc = spawn(SERVER, [], { stdio: ['pipe', 'pipe', 'inherit'] });
    this.exited = new Promise((resolve) => this.proc.on('exit', (code) => resolve(code)));
    this.buf = Buffer.alloc(0);
    this.messages = [];
    this.waiters = [];
    this.proc.stdout.on('data', (d) => {
      this.buf = Buffer.concat([this.buf, d]);
      for (;;) {
        const sep = this.buf.indexOf('\r\n\r\n');
        if (sep < 0) return;
        const m = /Content-Length: (\d+)/i.exec(this.buf.subarray(0, sep).toString());
        const n = Number(m[1]);
        if (this.buf.length < sep + 4 + n) return;
        const msg = JSON.parse(this.buf.subarray(sep + 4, sep + 4 + n).toString());
        this.buf = this.buf.subarray(sep + 4 + n);
        this.messages.push(msg);
        this.waiters = this.waiters.filter((w) => !w(msg));
      }
    });
  }
  bytes(b) { this.proc.stdin.write(b); }
  frame(body) {
    const b = Buffer.from(body);
    this.bytes(Buffer.concat([Buffer.from(`Content-Length: ${b.length}\r\n\r\n`), b]));
  }
  send(obj) { this.frame(JSON.stringify(obj)); }
  next(pred, ms = 20000) {
    const found = this.messages.find(pred);
    if (found) {
      this.messages.splice(this.messages.indexOf(found), 1);
      return Promise.resolve(found);
    }
    return new Promise((resolve, reject) => {
      const timer = setTimeout(() => reject(new Error('no reply; got ' + JSON.stringify(this.messages).slice(0, 500))), ms);
      this.waiters.push((m) => {
        if (!pred(m)) return false;
        clearTimeout(timer);
        this.messages.splice(this.messages.indexOf(m), 1);
        resolve(m);
        return true;
      });
    });
  }
  request(id, method, params) {
    this.send({ jsonrpc: '2.0', id, method, params });
    return this.next((m) => m.id === id);
  }
}

const isError = (code) => (m) => m.error && m.error.code === code;

test('bad input gets error replies, never a crash or a hang', { timeout: 90000 }, async () => {
  const s = new Raw();
  // Before initialize.
  const early = await s.request(1, 'textDocument/hover', {});
  assert.equal(early.error.code, -32002);

  // Not JSON; JSON but no object; an object without method; a bad id.
  s.frame('{"jsonrpc": "2.0", "id": 2, "method": ');
  assert.equal((await s.next(isError(-32700))).id, null);
  s.frame('[1, 2, 3]');
  await s.next(isError(-32600));
  s.frame('{"jsonrpc":"2.0","id":3}');
  assert.equal((await s.next(isError(-32600))).id, 3);
  s.frame('{"jsonrpc":"2.0","id":{"x":1},"method":"initialize"}');
  await s.next(isError(-32600));

  // Framing: no Content-Length, an unreadable one, an oversized one.
  s.bytes('Content-Type: application/json\r\n\r\n');
  await s.next((m) => m.error && /Content-Length/.test(m.error.message));
  s.bytes('Content-Length: many\r\n\r\n');
  await s.next((m) => m.error && /unreadable Content-Length/.test(m.error.message));
  s.bytes('Content-Length: 99999999999\r\n\r\n');
  await s.next((m) => m.error && /beyond the limit/.test(m.error.message));
  // The skipped body would be read for ever: restart on a fresh server.
  s.proc.kill();
  await s.exited;

  const t = new Raw();
  const init = await t.request(1, 'initialize', { capabilities: {} });
  assert.ok(init.result.capabilities);
  t.send({ jsonrpc: '2.0', method: 'initialized', params: {} });
  assert.equal((await t.request(2, 'initialize', { capabilities: {} })).error.code, -32600);
  assert.equal((await t.request(3, 'textDocument/frobnicate', {})).error.code, -32601);
  t.send({ jsonrpc: '2.0', method: 'textDocument/frobnicated', params: {} });
  await t.next((m) => m.method === 'window/logMessage' && /frobnicated/.test(m.params.message));

  // Wrong parameter types, an unopened document.
  assert.equal((await t.request(4, 'textDocument/hover', { textDocument: 7 })).error.code, -32602);
  assert.equal((await t.request(5, 'textDocument/hover', {
    textDocument: { uri: 'file:///nowhere.ilmr' }, position: { line: 0, character: 0 } })).error.code, -32602);
  t.send({ jsonrpc: '2.0', method: 'textDocument/didChange', params: { textDocument: { uri: 'file:///nowhere.ilmr' }, contentChanges: [] } });
  await t.next((m) => m.method === 'window/logMessage' && /not open/.test(m.params.message));

  // Out-of-range positions are clamped; negative ones are refused.
  const uri = uriOf('robust.ilmr');
  t.send({ jsonrpc: '2.0', method: 'textDocument/didOpen', params: { textDocument: { uri, languageId: 'ilmr', version: 1, text: 'speed(9)\n' } } });
  await t.next((m) => m.method === 'textDocument/publishDiagnostics' && m.params.uri === uri);
  const far = await t.request(6, 'textDocument/hover', { textDocument: { uri }, position: { line: 999, character: 999 } });
  assert.ok(!far.error);
  const neg = await t.request(7, 'textDocument/completion', { textDocument: { uri }, position: { line: -1, character: 0 } });
  assert.equal(neg.error.code, -32602);
  t.send({ jsonrpc: '2.0', method: 'textDocument/didChange', params: {
    textDocument: { uri, version: 2 },
    contentChanges: [{ range: { start: { line: 50, character: 9 }, end: { line: 70, character: 0 } }, text: 'goahead(1)\n' }] } });
  const appended = await t.next((m) => m.method === 'textDocument/publishDiagnostics' && m.params.version === 2);
  assert.deepEqual(appended.params.diagnostics.map((d) => d.code), ['CheckSpeedAboveMax']);

  // A 10 MB document: one diagnostic about its size or a full check, in time.
  const line = 'goahead(1)\n';
  const big = line.repeat(Math.ceil(10e6 / line.length));
  const started = Date.now();
  const bigUri = uriOf('big.ilmr');
  t.send({ jsonrpc: '2.0', method: 'textDocument/didOpen', params: { textDocument: { uri: bigUri, languageId: 'ilmr', version: 1, text: big } } });
  const bigDiags = await t.next((m) => m.method === 'textDocument/publishDiagnostics' && m.params.uri === bigUri, 60000);
  assert.ok(Array.isArray(bigDiags.params.diagnostics));
  const hover = await t.request(8, 'textDocument/hover', { textDocument: { uri: bigUri }, position: { line: 500000, character: 2 } });
  assert.match(hover.result.contents.value, /goahead/);
  console.log(`10 MB document: diagnostics and a hover in ${Date.now() - started} ms`);

  // Shutdown: then every request is refused, and exit gives 0.
  assert.equal((await t.request(9, 'shutdown', null)).result, null);
  assert.equal((await t.request(10, 'textDocument/hover', { textDocument: { uri }, position: { line: 0, character: 0 } })).error.code, -32600);
  t.send({ jsonrpc: '2.0', method: 'exit' });
  assert.equal(await t.exited, 0);
});

test('exit without shutdown gives 1; end of input ends the server', { timeout: 20000 }, async () => {
  const a = new Raw();
  await a.request(1, 'initialize', { capabilities: {} });
  a.send({ jsonrpc: '2.0', method: 'exit' });
  assert.equal(await a.exited, 1);
  const b = new Raw();
  await b.request(1, 'initialize', { capabilities: {} });
  b.proc.stdin.end();
  assert.equal(await b.exited, 1);
});
