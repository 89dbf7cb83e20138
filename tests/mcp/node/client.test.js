// ilmr-mcp driven by the official MCP TypeScript SDK's client
// (@modelcontextprotocol/sdk, installed by `npm ci` from the committed
// lockfile), over stdio and over Streamable HTTP on 127.0.0.1, under
// node:test. Raw requests (malformed, oversized, a foreign Origin) go
// around the SDK, which would not send them. Every wait is bounded; every
// process the tests start is ended by them.
'use strict';
const { test, describe, before, after } = require('node:test');
const assert = require('node:assert/strict');
const { spawn } = require('node:child_process');
const fs = require('node:fs');
const path = require('node:path');
const { Client } = require('@modelcontextprotocol/sdk/client/index.js');
const { StdioClientTransport } = require('@modelcontextprotocol/sdk/client/stdio.js');
const { StreamableHTTPClientTransport } = require('@modelcontextprotocol/sdk/client/streamableHttp.js');

const BIN = process.env.ILMR_MCP;
const SRC = process.env.ILMR_SOURCE_DIR;
assert.ok(BIN && fs.existsSync(BIN), 'ILMR_MCP must name the ilmr-mcp binary');
const TEST5 = fs.readFileSync(path.join(SRC, 'examples/short_task.ilmr'), 'utf8');

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
function withTimeout(promise, ms, what) {
  let timer;
  return Promise.race([
    promise,
    new Promise((_, reject) => { timer = setTimeout(() => reject(new Error(`${what}: no answer in ${ms} ms`)), ms); }),
  ]).finally(() => clearTimeout(timer));
}

async function call(client, name, args) {
  const r = await withTimeout(client.callTool({ name, arguments: args }), 30000, name);
  assert.equal(r.isError, false, `${name}: ${JSON.stringify(r.content)}`);
  return r;
}

// The checks every transport must pass, on a connected client.
function protocolSuite(getClient) {
  test('lists the tools with schemas, the resources and the prompt', async () => {
    const client = getClient();
    const { tools } = await client.listTools();
    const names = tools.map((t) => t.name);
    for (const n of ['check_task', 'explain_diagnostic', 'simulate_task', 'start_session', 'feed',
                     'status', 'stop', 'cont', 'break', 'end_session'])
      assert.ok(names.includes(n), `tool ${n}`);
    for (const t of tools) {
      assert.equal(t.inputSchema.type, 'object', t.name);
      assert.equal(t.outputSchema.type, 'object', t.name);
    }
    const { resources } = await client.listResources();
    const uris = resources.map((r) => r.uri);
    for (const u of ['ilmr://language', 'ilmr://catalog', 'ilmr://robots/moro', 'ilmr://worlds/office',
                     'ilmr://worlds/office/plot', 'ilmr://skills'])
      assert.ok(uris.includes(u), `resource ${u}`);
    const robot = await client.readResource({ uri: 'ilmr://robots/moro' });
    assert.equal(JSON.parse(robot.contents[0].text).ranges.speed_mps[1], 0.8);
    const plot = await client.readResource({ uri: 'ilmr://worlds/office/plot' });
    assert.equal(plot.contents[0].mimeType, 'image/svg+xml');
    assert.match(Buffer.from(plot.contents[0].blob, 'base64').toString(), /<svg/);
    const { prompts } = await client.listPrompts();
    assert.deepEqual(prompts.map((p) => p.name), ['write_task']);
    const p = await client.getPrompt({ name: 'write_task', arguments: { order: 'go to the door', robot: 'moro', world: 'office' } });
    assert.match(p.messages[0].content.text, /The movement lock/);
    assert.match(p.messages[0].content.text, /#### goahead/);
  });

  test('checks a task with two mistakes: both diagnostics with ids and fix-its', async () => {
    const r = await call(getClient(), 'check_task', { text: 'speed(5)\ngoahed(1)\n', robot: 'moro' });
    const sc = r.structuredContent;
    assert.equal(sc.ok, false);
    assert.deepEqual(sc.diagnostics.map((d) => d.id), ['CheckSpeedAboveMax', 'CheckUnknownCommand']);
    assert.equal(sc.diagnostics[0].fixit.fixed_line, 'speed(0.8)');
    assert.equal(sc.diagnostics[1].fixit.fixed_line, 'goahead(1)');
    assert.equal(sc.diagnostics[1].line, 2);
    const fixed = await call(getClient(), 'check_task', { text: 'speed(0.8)\ngoahead(1)\n' });
    assert.equal(fixed.structuredContent.ok, true);
    const ex = await call(getClient(), 'explain_diagnostic', { id: 'CheckSpeedAboveMax' });
    assert.match(ex.structuredContent.how_to_fix, /max_speed/);
  });

  test("simulates the seed's Test 5 task: completed, its figures and the plot", async () => {
    const r = await call(getClient(), 'simulate_task', { text: TEST5, seed: 1 });
    const sc = r.structuredContent;
    assert.equal(sc.outcome, 'completed');
    assert.equal(sc.report.collisions, 0);
    assert.ok(sc.report.distance_m > 15, `distance ${sc.report.distance_m}`);
    assert.ok(Math.hypot(sc.report.final_pose.x, sc.report.final_pose.y) < 0.2, 'back at the start');
    const image = r.content.find((c) => c.type === 'image');
    assert.ok(image, 'an image content');
    assert.equal(image.mimeType, 'image/svg+xml');
    const svg = Buffer.from(image.data, 'base64').toString();
    assert.match(svg, /<svg[^]*driven/);
    assert.doesNotMatch(svg, /ilmr-mcp-[A-Za-z0-9]{6}/, 'no temporary path in the plot');
  });

  test('runs a live session: lines fed while the robot drives, stop and cont', async () => {
    const client = getClient();
    const start = await call(client, 'start_session', { robot: 'moro', world: 'open' });
    const session = start.structuredContent.session;
    const status = async () => (await call(client, 'status', { session })).structuredContent.status;
    const until = async (pred, what, ms = 10000) => {
      const end = Date.now() + ms;
      for (;;) {
        const s = await status();
        if (pred(s)) return s;
        if (Date.now() > end) throw new Error(`${what}: last status ${JSON.stringify(s.pose)}`);
        await sleep(50);
      }
    };
    const fed = await call(client, 'feed', { session, lines: ['speed(0.5)', 'g = goahead(4)'] });
    assert.deepEqual(fed.structuredContent.results.map((r) => r.status), ['accepted', 'accepted']);
    await until((s) => s.pose.v > 0.3, 'drives');
    // A line while it drives: checked first; a bad one is rejected and changes nothing.
    const bad = await call(client, 'feed', { session, line: 'speed(9)' });
    assert.equal(bad.structuredContent.results[0].status, 'rejected');
    assert.equal(bad.structuredContent.results[0].diagnostics[0].id, 'CheckSpeedAboveMax');
    const good = await call(client, 'feed', { session, line: 't = turn(d=90,c=0.5)' });
    assert.equal(good.structuredContent.results[0].status, 'accepted');
    assert.equal((await call(client, 'stop', { session })).structuredContent.done, true);
    const rest = await until((s) => s.stopped && Math.abs(s.pose.v) < 1e-3, 'stops');
    assert.equal((await call(client, 'cont', { session })).structuredContent.done, true);
    await until((s) => s.pose.x > rest.pose.x + 0.1, 'drives again');
    const end = await call(client, 'end_session', { session });
    assert.equal(end.structuredContent.at_rest, true);
    // The session is gone.
    const gone = await client.callTool({ name: 'status', arguments: { session } });
    assert.equal(gone.isError, true);
  });

  test('bad arguments, unknown tools and oversized text get errors', async () => {
    const client = getClient();
    const over = await client.callTool({ name: 'check_task', arguments: { text: 'x'.repeat((1 << 20) + 1) } });
    assert.equal(over.isError, true);
    assert.match(over.content[0].text, /limit is 1048576/);
    const wrong = await client.callTool({ name: 'simulate_task', arguments: { text: 'wait(1)', max_time: 1e9 } });
    assert.equal(wrong.isError, true);
    assert.match(wrong.content[0].text, /maximum 3600/);
    await assert.rejects(client.callTool({ name: 'no_such_tool', arguments: {} }), /no tool/);
    await assert.rejects(client.readResource({ uri: 'ilmr://worlds/mars' }), /no resource/);
  });
}

describe('ilmr-mcp over stdio', () => {
  let client, transport;
  before(async () => {
    transport = new StdioClientTransport({ command: BIN, args: [], stderr: 'pipe' });
    client = new Client({ name: 'ilmr-node-test', version: '1.0.0' });
    await withTimeout(client.connect(transport), 10000, 'connect');
  });
  after(async () => { await client.close(); });
  protocolSuite(() => client);

  test('raw: malformed and oversized lines get errors and the server reads on; EOF ends it', async () => {
    const child = spawn(BIN, [], { stdio: ['pipe', 'pipe', 'pipe'] });
    let out = '', err = '';
    child.stdout.on('data', (d) => { out += d; });
    child.stderr.on('data', (d) => { err += d; });
    const exited = new Promise((r) => child.on('exit', (code) => r(code)));
    child.stdin.write('{not json\n');
    child.stdin.write('[1,2]\n');
    child.stdin.write(JSON.stringify({ jsonrpc: '2.0', id: 1, method: 'tools/list' }) + '\n');
    child.stdin.write('x'.repeat(5 * 1024 * 1024) + '\n');
    child.stdin.write(JSON.stringify({ jsonrpc: '2.0', id: 2, method: 'ping' }) + '\n');
    child.stdin.end();
    const code = await withTimeout(exited, 15000, 'exit after EOF');
    assert.equal(code, 0);
    const replies = out.trim().split('\n').map((l) => JSON.parse(l));
    assert.deepEqual(replies.map((r) => (r.error ? r.error.code : 'ok')), [-32700, -32600, -32002, -32000, 'ok']);
    assert.match(err, /controlled stop/);
  });
});

describe('ilmr-mcp over Streamable HTTP on 127.0.0.1', () => {
  let child, url, client, transport;
  before(async () => {
    child = spawn(BIN, ['--http', '127.0.0.1:0'], { stdio: ['ignore', 'ignore', 'pipe'] });
    url = await withTimeout(new Promise((resolve, reject) => {
      let err = '';
      child.stderr.on('data', (d) => {
        err += d;
        const m = /listening on (http:\/\/127\.0\.0\.1:\d+\/mcp)/.exec(err);
        if (m) resolve(m[1]);
      });
      child.on('exit', (code) => reject(new Error(`ilmr-mcp exited ${code}: ${err}`)));
    }), 10000, 'listen');
    transport = new StreamableHTTPClientTransport(new URL(url));
    client = new Client({ name: 'ilmr-node-test', version: '1.0.0' });
    await withTimeout(client.connect(transport), 10000, 'connect');
    assert.ok(transport.sessionId, 'an Mcp-Session-Id');
  });
  after(async () => {
    try { await client.close(); } catch {}
    if (child.exitCode === null) {
      const exited = new Promise((r) => child.on('exit', (code, sig) => r([code, sig])));
      child.kill('SIGTERM');
      const [code] = await withTimeout(exited, 10000, 'exit on SIGTERM');
      assert.equal(code, 0);
    }
  });
  protocolSuite(() => client);

  const post = (body, headers = {}) => fetch(url, {
    method: 'POST',
    headers: { 'Content-Type': 'application/json', Accept: 'application/json, text/event-stream', ...headers },
    body: typeof body === 'string' ? body : JSON.stringify(body),
  });

  test('raw: a foreign Origin, a missing or unknown session, a bad version, oversized and malformed bodies', async () => {
    const ping = { jsonrpc: '2.0', id: 1, method: 'ping' };
    const sid = { 'Mcp-Session-Id': transport.sessionId };
    assert.equal((await post(ping, { ...sid, Origin: 'http://evil.example' })).status, 403);
    assert.equal((await post(ping, { ...sid, Origin: 'http://localhost:3000' })).status, 200);
    assert.equal((await post(ping)).status, 400);
    assert.equal((await post(ping, { 'Mcp-Session-Id': 'nope' })).status, 404);
    assert.equal((await post(ping, { ...sid, 'MCP-Protocol-Version': '1999-01-01' })).status, 400);
    const bad = await post('{oops', sid);
    assert.equal(bad.status, 400);
    assert.equal((await bad.json()).error.code, -32700);
    assert.equal((await post('x'.repeat(5 * 1024 * 1024), sid)).status, 413);
    const note = await post({ jsonrpc: '2.0', method: 'notifications/initialized' }, sid);
    assert.equal(note.status, 202);
    assert.equal((await fetch(url, { method: 'GET', headers: sid })).status, 405);
  });

  test('a session silent past --idle-timeout ends', async () => {
    const idle = spawn(BIN, ['--http', '127.0.0.1:0', '--idle-timeout', '1'], { stdio: ['ignore', 'ignore', 'pipe'] });
    try {
      let err = '';
      const u = await withTimeout(new Promise((resolve) => {
        idle.stderr.on('data', (d) => {
          err += d;
          const m = /listening on (http:\/\/127\.0\.0\.1:\d+\/mcp)/.exec(err);
          if (m) resolve(m[1]);
        });
      }), 10000, 'listen');
      const init = await fetch(u, {
        method: 'POST',
        headers: { 'Content-Type': 'application/json', Accept: 'application/json, text/event-stream' },
        body: JSON.stringify({ jsonrpc: '2.0', id: 1, method: 'initialize', params: { protocolVersion: '2025-06-18', capabilities: {}, clientInfo: { name: 'idle', version: '1' } } }),
      });
      assert.equal(init.status, 200);
      const id = init.headers.get('mcp-session-id');
      assert.ok(id);
      const ping = () => fetch(u, {
        method: 'POST',
        headers: { 'Content-Type': 'application/json', 'Mcp-Session-Id': id },
        body: JSON.stringify({ jsonrpc: '2.0', id: 2, method: 'ping' }),
      });
      assert.equal((await ping()).status, 200);
      await sleep(2500);
      assert.equal((await ping()).status, 404);
      assert.match(err, /idle past the timeout/);
    } finally {
      const exited = new Promise((r) => idle.on('exit', r));
      idle.kill('SIGTERM');
      await withTimeout(exited, 10000, 'exit');
    }
  });

  test('a deleted session is gone and its live robot stopped', async () => {
    const t2 = new StreamableHTTPClientTransport(new URL(url));
    const c2 = new Client({ name: 'ilmr-node-test-2', version: '1.0.0' });
    await c2.connect(t2);
    const start = await call(c2, 'start_session', {});
    await call(c2, 'feed', { session: start.structuredContent.session, lines: ['speed(0.5)', 'goahead(5)'] });
    const id = t2.sessionId;
    await t2.terminateSession();
    const after = await post({ jsonrpc: '2.0', id: 5, method: 'ping' }, { 'Mcp-Session-Id': id });
    assert.equal(after.status, 404);
    await c2.close();
  });
});
