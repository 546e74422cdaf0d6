// Several pageturn instances behind real nginx, with docker/nginx.conf itself
// (only its `server` and `listen` lines rewritten for loopback): sessions reach
// every instance, static files pass through, and when one instance dies new
// readers are served by the other. Run by scripts/test, or:
//   node --test tests/docker/nginx.test.mjs
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const sourceDir = process.env.PAGETURN_SOURCE_DIR ?? path.resolve(here, '../..');
const binaryDir = process.env.PAGETURN_BINARY_DIR ?? path.join(sourceDir, 'build/release');
const pageturn = path.join(binaryDir, 'pageturn');
const nginxBin = ['/usr/sbin/nginx', '/usr/bin/nginx'].find((p) => fs.existsSync(p));
const WebSocket = createRequire(path.join(sourceDir, 'web/package.json'))('ws');

const instances = [];
let nginx;
let port;
let prefix;

/** Starts `pageturn serve` on an ephemeral port; resolves with its port. */
function startInstance() {
  const child = spawn(pageturn, ['serve', '--port', '0', '--web-root', path.join(sourceDir, 'web'),
    '--log-level', 'warn'], { stdio: ['ignore', 'pipe', 'inherit'] });
  return new Promise((resolve, reject) => {
    let out = '';
    child.stdout.on('data', (chunk) => {
      out += chunk;
      const m = out.match(/listening on http:\/\/[^:]+:(\d+)\//);
      if (m) resolve({ child, port: Number(m[1]) });
    });
    child.on('exit', (code) => reject(new Error(`pageturn serve exited with ${code}`)));
  });
}

function freePort() {
  return new Promise((resolve) => {
    const s = net.createServer();
    s.listen(0, '127.0.0.1', () => { const p = s.address().port; s.close(() => resolve(p)); });
  });
}

async function waitForPort(p) {
  for (let k = 0; k < 100; ++k) {
    const ok = await new Promise((resolve) => {
      const c = net.connect(p, '127.0.0.1', () => { c.end(); resolve(true); });
      c.on('error', () => resolve(false));
    });
    if (ok) return;
    await new Promise((r) => setTimeout(r, 50));
  }
  throw new Error(`nothing listens on ${p}`);
}

async function metric(instancePort, name) {
  const text = await (await fetch(`http://127.0.0.1:${instancePort}/metrics`)).text();
  const line = text.split('\n').find((l) => l.startsWith(`${name} `));
  return line ? Number(line.split(' ')[1]) : NaN;
}

/** One reader through nginx: hello → ready, grab → a geometry frame. */
async function read() {
  const ws = new WebSocket(`ws://127.0.0.1:${port}/ws`);
  await new Promise((resolve, reject) => { ws.once('open', resolve); ws.once('error', reject); });
  const messages = [];
  const next = () => new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error('no message within 10 s')), 10000);
    ws.once('message', (data, isBinary) => { clearTimeout(timer); resolve({ data, isBinary }); });
  });
  ws.send(JSON.stringify({ type: 'hello', protocol: 1, model: 'cone', grid: [8, 12] }));
  const ready = JSON.parse((await next()).data.toString());
  messages.push(ready);
  ws.send(JSON.stringify({ type: 'grab', seq: 1, x: 0.05, y: 0.01 }));
  const frame = await next();
  ws.close();
  return { ready, frame };
}

before(async () => {
  if (!nginxBin) return;
  instances.push(await startInstance(), await startInstance());
  port = await freePort();
  prefix = fs.mkdtempSync(path.join(os.tmpdir(), 'pageturn-nginx-'));
  let conf = fs.readFileSync(path.join(sourceDir, 'docker/nginx.conf'), 'utf8');
  const upstreams = instances
    .map((i) => `server 127.0.0.1:${i.port} max_fails=1 fail_timeout=5s;`).join('\n    ');
  conf = conf.replace(/(\s*server pageturn-\d+:8080[^;]*;)+/, `\n    ${upstreams}`)
    .replace(/listen 8080;/, `listen 127.0.0.1:${port};`)
    .replace(/worker_processes auto;/, 'worker_processes 1;')
    .replace(/http \{/, `http {\n  client_body_temp_path ${prefix}/body;\n  proxy_temp_path ${prefix}/proxy;\n` +
      `  fastcgi_temp_path ${prefix}/fcgi;\n  uwsgi_temp_path ${prefix}/uwsgi;\n  scgi_temp_path ${prefix}/scgi;`);
  assert.match(conf, new RegExp(`server 127.0.0.1:${instances[1].port}`));
  fs.writeFileSync(path.join(prefix, 'nginx.conf'), conf);
  nginx = spawn(nginxBin, ['-p', prefix, '-c', path.join(prefix, 'nginx.conf'), '-g', 'daemon off;'],
    { stdio: ['ignore', 'inherit', 'inherit'] });
  await waitForPort(port);
});

after(() => {
  if (nginx && nginx.exitCode === null) nginx.kill('SIGTERM');
  for (const i of instances) if (i.child.exitCode === null) i.child.kill('SIGKILL');
  if (prefix) fs.rmSync(prefix, { recursive: true, force: true });
});

test('readers through nginx reach every instance and get frames', { skip: !nginxBin && 'nginx is not installed' }, async () => {
  const page = await fetch(`http://127.0.0.1:${port}/`);
  // The instances' /metrics is not served to the internet through nginx.
  assert.equal((await fetch(`http://127.0.0.1:${port}/metrics`)).status, 404);
  assert.equal(page.status, 200);
  assert.match(page.headers.get('content-type'), /text\/html/);
  const readers = await Promise.all(Array.from({ length: 8 }, () => read()));
  for (const { ready, frame } of readers) {
    assert.equal(ready.type, 'ready');
    assert.equal(ready.model, 'cone');
    assert.equal(frame.isBinary, true);
    assert.equal(frame.data.subarray(0, 4).toString('latin1'), 'PTRN');
  }
  for (const i of instances) {
    assert.ok(await metric(i.port, 'pageturn_sessions_opened_total') >= 1,
      `instance on ${i.port} got no session`);
  }
});

test('when one instance dies, new readers are served by the other', { skip: !nginxBin && 'nginx is not installed' }, async () => {
  const [dead, alive] = instances;
  const before = await metric(alive.port, 'pageturn_sessions_opened_total');
  dead.child.kill('SIGKILL');
  await new Promise((r) => dead.child.once('exit', r));
  for (let k = 0; k < 4; ++k) {
    const { ready, frame } = await read();
    assert.equal(ready.type, 'ready');
    assert.equal(frame.isBinary, true);
  }
  assert.ok(await metric(alive.port, 'pageturn_sessions_opened_total') >= before + 4);
});
