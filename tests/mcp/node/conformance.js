// The MCP conformance suite (@modelcontextprotocol/conformance, from the
// committed lockfile) runs its server scenarios against `ilmr-mcp --http` on
// 127.0.0.1. Scenarios that need the suite's own test tools, resources and
// prompts (test_simple_text, test://static-text, …) or capabilities ilmr-mcp
// does not offer are listed in conformance-baseline.yml with the reason; the
// suite fails on any other failure, and on a listed one that passes.
// Bounded in time; the server is stopped (SIGTERM) at the end.
'use strict';
const { spawn } = require('node:child_process');
const fs = require('node:fs');
const os = require('node:os');
const path = require('node:path');

const BIN = process.env.ILMR_MCP;
const BASELINE = process.env.MCP_BASELINE;
const SUITE = path.join(process.env.MCP_NODE_MODULES, '@modelcontextprotocol/conformance/dist/index.js');
const LIMIT_MS = 180000;

function fail(why) {
  console.error(`mcp_conformance: ${why}`);
  process.exitCode = 1;
}

async function main() {
  const server = spawn(BIN, ['--http', '127.0.0.1:0'], { stdio: ['ignore', 'ignore', 'pipe'] });
  let log = '';
  const url = await new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`no banner in 10 s: ${log}`)), 10000);
    server.stderr.on('data', (d) => {
      log += d;
      const m = /listening on (http:\/\/127\.0\.0\.1:\d+\/mcp)/.exec(log);
      if (m) { clearTimeout(timer); resolve(m[1]); }
    });
    server.on('exit', (code) => reject(new Error(`ilmr-mcp exited ${code}: ${log}`)));
  });
  // The suite's results go to a folder of its own, removed whatever happens.
  const out = fs.mkdtempSync(path.join(os.tmpdir(), 'ilmr-mcp-conformance-'));
  let code;
  try {
    const suite = spawn(process.execPath, [SUITE, 'server', '--url', url, '--expected-failures', BASELINE, '-o', out],
                        { stdio: ['ignore', 'inherit', 'inherit'] });
    const timer = setTimeout(() => { fail(`the suite ran past ${LIMIT_MS} ms`); suite.kill('SIGKILL'); }, LIMIT_MS);
    code = await new Promise((r) => suite.on('exit', (c) => r(c)));
    clearTimeout(timer);
  } finally {
    fs.rmSync(out, { recursive: true, force: true });
  }
  if (code !== 0) fail(`the conformance suite exited ${code} (a failure not in ${path.basename(BASELINE)}, or a listed one that now passes)`);
  const stopped = new Promise((r) => server.on('exit', (c) => r(c)));
  server.kill('SIGTERM');
  const serverCode = await Promise.race([stopped, new Promise((r) => setTimeout(() => r('timeout'), 10000))]);
  if (serverCode !== 0) { fail(`ilmr-mcp did not end cleanly on SIGTERM: ${serverCode}\n${log}`); server.kill('SIGKILL'); }
}

main().catch((e) => { fail(e.stack || String(e)); process.exit(1); });
