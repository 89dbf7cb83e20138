// A real LSP client session against ilmr-lsp: the protocol library VS Code's
// own client is built on (vscode-languageserver-protocol over vscode-jsonrpc),
// talking to the server binary over its stdio. Shared by the session tests.
'use strict';
const { spawn } = require('node:child_process');
const fs = require('node:fs');
const os = require('node:os');
const path = require('node:path');
const rpc = require('vscode-languageserver-protocol/node');

const SERVER = process.env.ILMR_LSP;
if (!SERVER) throw new Error('set ILMR_LSP to the ilmr-lsp binary');

// Every scratch workspace of this test process, removed when it exits
// (passed or failed): a test run leaves nothing in the temporary directory.
const workspaces = [];
process.on('exit', () => {
  for (const root of workspaces) fs.rmSync(root, { recursive: true, force: true });
});

// A scratch workspace: a fresh folder under the temporary directory holding
// `files` (name -> text), e.g. a skill folder with one skill and a task file.
function makeWorkspace(files) {
  const root = fs.mkdtempSync(path.join(os.tmpdir(), 'ilmr-lsp-test-'));
  workspaces.push(root);
  for (const [name, text] of Object.entries(files)) {
    const p = path.join(root, name);
    fs.mkdirSync(path.dirname(p), { recursive: true });
    fs.writeFileSync(p, text);
  }
  return root;
}

function uriOf(p) {
  return 'file://' + p.split('/').map(encodeURIComponent).join('/');
}

class Session {
  constructor(args = []) {
    this.proc = spawn(SERVER, ['--stdio', ...args], { stdio: ['pipe', 'pipe', 'inherit'] });
    this.exited = new Promise((resolve) => this.proc.on('exit', (code) => resolve(code)));
    this.conn = rpc.createProtocolConnection(
      new rpc.StreamMessageReader(this.proc.stdout),
      new rpc.StreamMessageWriter(this.proc.stdin));
    this.diagnostics = new Map();  // uri -> latest PublishDiagnosticsParams
    this.waiters = [];
    this.logs = [];
    this.serverRequests = [];
    this.conn.onNotification(rpc.PublishDiagnosticsNotification.type, (p) => {
      this.diagnostics.set(p.uri, p);
      this.waiters = this.waiters.filter((w) => !w(p));
    });
    this.conn.onNotification(rpc.LogMessageNotification.type, (p) => this.logs.push(p));
    this.conn.onRequest((method, params) => {
      this.serverRequests.push({ method, params });
      return null;
    });
    this.conn.listen();
  }

  // Resolves with the first published diagnostics of `uri` that satisfy `pred`.
  waitDiagnostics(uri, pred = () => true, ms = 10000) {
    const last = this.diagnostics.get(uri);
    if (last && pred(last)) return Promise.resolve(last);
    return new Promise((resolve, reject) => {
      const timer = setTimeout(() => reject(new Error(`no matching diagnostics for ${uri} in ${ms} ms; last: ` +
        JSON.stringify(this.diagnostics.get(uri)))), ms);
      this.waiters.push((p) => {
        if (p.uri !== uri || !pred(p)) return false;
        clearTimeout(timer);
        resolve(p);
        return true;
      });
    });
  }

  request(type, params) { return this.conn.sendRequest(type, params); }
  notify(type, params) { return this.conn.sendNotification(type, params); }

  async initialize(root, capabilities, initializationOptions) {
    const result = await this.request(rpc.InitializeRequest.type, {
      processId: process.pid,
      rootUri: uriOf(root),
      capabilities,
      initializationOptions,
      workspaceFolders: [{ uri: uriOf(root), name: 'test' }],
    });
    await this.notify(rpc.InitializedNotification.type, {});
    return result;
  }

  open(uri, text, version = 1) {
    return this.notify(rpc.DidOpenTextDocumentNotification.type, {
      textDocument: { uri, languageId: 'ilmr', version, text },
    });
  }

  change(uri, version, contentChanges) {
    return this.notify(rpc.DidChangeTextDocumentNotification.type, {
      textDocument: { uri, version }, contentChanges,
    });
  }

  async close() {
    await this.request(rpc.ShutdownRequest.type, undefined);
    await this.notify(rpc.ExitNotification.type, undefined);
    const code = await this.exited;
    this.conn.dispose();
    return code;
  }
}

// Applies LSP TextEdits (non-overlapping) to text, UTF-16 positions.
function applyEdits(text, edits) {
  const lines = text.split('\n');
  const offset = (p) => {
    let o = 0;
    for (let i = 0; i < p.line; i++) o += lines[i].length + 1;
    return o + p.character;
  };
  const sorted = [...edits].sort((a, b) => offset(b.range.start) - offset(a.range.start));
  for (const e of sorted) {
    text = text.slice(0, offset(e.range.start)) + e.newText + text.slice(offset(e.range.end));
  }
  return text;
}

module.exports = { rpc, Session, makeWorkspace, uriOf, applyEdits };
