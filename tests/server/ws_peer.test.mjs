// An independent WebSocket peer: the npm package `ws` (not Beast) against the
// real `pageturn serve`, with its own reading of the binary frame from
// protocol/PROTOCOL.md. Run by ctest, or: node --test tests/server/ws_peer.test.mjs
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { spawn, spawnSync } from 'node:child_process';
import { createRequire } from 'node:module';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const sourceDir = process.env.PAGETURN_SOURCE_DIR ?? path.resolve(here, '../..');
const binaryDir = process.env.PAGETURN_BINARY_DIR ?? path.join(sourceDir, 'build/release');
const pageturn = path.join(binaryDir, 'pageturn');
// `ws` is a dev dependency of web/package.json.
const WebSocket = createRequire(path.join(sourceDir, 'web/package.json'))('ws');

let server;
let port;

before(async () => {
  server = spawn(pageturn, ['serve', '--port', '0', '--web-root', path.join(sourceDir, 'web'),
    '--log-level', 'warn'], { stdio: ['ignore', 'pipe', 'inherit'] });
  port = await new Promise((resolve, reject) => {
    let out = '';
    server.stdout.on('data', (chunk) => {
      out += chunk;
      const m = out.match(/listening on http:\/\/[^:]+:(\d+)\//);
      if (m) resolve(Number(m[1]));
    });
    server.on('exit', (code) => reject(new Error(`pageturn serve exited with ${code}`)));
  });
});

after(() => {
  if (server.exitCode === null) server.kill('SIGKILL');
});

/** Opens a connection and returns it with a queue-backed next() for messages. */
async function connect() {
  const ws = new WebSocket(`ws://127.0.0.1:${port}/ws`);
  const queue = [];
  const waiters = [];
  let closed = null;
  ws.on('message', (data, isBinary) => {
    const m = { data, isBinary };
    if (waiters.length) waiters.shift()(m); else queue.push(m);
  });
  ws.on('close', (code) => {
    closed = code;
    while (waiters.length) waiters.shift()(null);
  });
  await new Promise((resolve, reject) => { ws.once('open', resolve); ws.once('error', reject); });
  const next = () => new Promise((resolve, reject) => {
    if (queue.length) return resolve(queue.shift());
    if (closed !== null) return resolve(null);
    const timer = setTimeout(() => reject(new Error('no message within 10 s')), 10000);
    waiters.push((m) => { clearTimeout(timer); resolve(m); });
  });
  const json = async () => {
    const m = await next();
    assert.ok(m, 'connection closed');
    assert.equal(m.isBinary, false, 'expected a text message');
    return JSON.parse(m.data.toString('utf8'));
  };
  return { ws, next, json, closeCode: () => closed };
}

/** The binary frame, read from the byte layout alone. */
function readFrame(buf) {
  assert.equal(buf.toString('latin1', 0, 4), 'PTRN');
  const f = {
    version: buf.readUInt8(4), kind: buf.readUInt8(5), encoding: buf.readUInt8(6),
    flags: buf.readUInt8(7), seq: buf.readUInt32LE(8), nx: buf.readUInt16LE(12),
    ny: buf.readUInt16LE(14), count: buf.readUInt32LE(16), progress: buf.readFloatLE(20),
    offset: [0, 1, 2].map((a) => buf.readFloatLE(24 + 4 * a)),
    scale: [0, 1, 2].map((a) => buf.readFloatLE(36 + 4 * a)),
  };
  f.points = [];
  const q16 = f.encoding === 1;
  let at = 64;
  for (let k = 0; k < f.count; ++k) {
    const p = [];
    for (let a = 0; a < 3; ++a) {
      if (q16) { p.push(f.offset[a] + f.scale[a] * buf.readUInt16LE(at)); at += 2; }
      else { p.push(buf.readFloatLE(at)); at += 4; }
    }
    f.points.push(p);
  }
  assert.equal(at, buf.length, 'grid frame length is header + points');
  return f;
}

function solve(model, grid, x, y) {
  const r = spawnSync(pageturn, ['solve', '--model', model, '--grid', grid, '--pointer', `${x},${y}`,
    '--format', 'json'], { encoding: 'utf8' });
  assert.equal(r.status, 0, r.stderr);
  return JSON.parse(r.stdout);
}

test('hello, ready, grab: a q16 frame equal to pageturn solve', async () => {
  const c = await connect();
  c.ws.send(JSON.stringify({ type: 'hello', model: 'cone', grid: [10, 14], encoding: 'q16' }));
  const ready = await c.json();
  assert.equal(ready.type, 'ready');
  assert.equal(ready.model, 'cone');
  assert.deepEqual(ready.grid, [10, 14]);
  assert.equal(ready.source, 'live');
  assert.ok(ready.models.includes('peel3d'));
  assert.ok(ready.limits.max_message_bytes > 0);

  c.ws.send(JSON.stringify({ type: 'grab', seq: 7, x: 0.1, y: 0.03 }));
  const m = await c.next();
  assert.ok(m.isBinary);
  const f = readFrame(m.data);
  assert.equal(f.version, 1);
  assert.equal(f.kind, 0);
  assert.equal(f.seq, 7);
  assert.equal(f.nx, 10);
  assert.equal(f.ny, 14);
  const want = solve('cone', '10x14', 0.1, 0.03).vertices;
  assert.equal(f.points.length, want.length);
  for (let k = 0; k < want.length; ++k)
    for (let a = 0; a < 3; ++a) {
      const tol = f.scale[a] / 2 + 1e-6;  // half a step, plus f32 rounding of the header
      assert.ok(Math.abs(f.points[k][a] - want[k][a]) <= tol,
        `vertex ${k} axis ${a}: ${f.points[k][a]} vs ${want[k][a]}`);
    }
  c.ws.close();
});

test('bad input is answered with an error and the connection keeps working', async () => {
  const c = await connect();
  c.ws.send(JSON.stringify({ type: 'hello', model: 'peel3d', encoding: 'f32' }));
  assert.equal((await c.json()).type, 'ready');
  const table = [
    ['{"type":', 'bad_json'],
    ['{"type":"grab","seq":1,"x":"far","y":0}', 'bad_message'],
    ['{"type":"grab","seq":2,"x":1e300,"y":0}', 'out_of_range'],
    ['{"type":"hello","protocol":9}', 'unsupported_protocol'],
    ['{"type":"model","model":"nope"}', 'unknown_model'],
    ['{"type":"model","model":"spring-bend"}', 'not_cached'],
  ];
  let seq = 10;
  for (const [text, code] of table) {
    c.ws.send(text);
    const e = await c.json();
    assert.equal(e.type, 'error');
    assert.equal(e.code, code, text);
    c.ws.send(JSON.stringify({ type: 'grab', seq: ++seq, x: 0.02 + seq / 1000, y: 0.02 }));
    const m = await c.next();
    assert.ok(m.isBinary, `a frame after ${code}`);
    assert.equal(readFrame(m.data).seq, seq);
  }
  c.ws.send(Buffer.from([1, 2, 3]), { binary: true });
  assert.equal((await c.json()).code, 'binary_not_expected');
  c.ws.close();
});

test('SIGTERM closes the session with going_away and the server exits', async () => {
  const c = await connect();
  c.ws.send(JSON.stringify({ type: 'hello' }));
  assert.equal((await c.json()).type, 'ready');
  const exited = new Promise((resolve) => server.once('exit', (code) => resolve(code)));
  server.kill('SIGTERM');
  assert.equal(await c.next(), null);
  assert.equal(c.closeCode(), 1001);
  assert.equal(await exited, 0);
});
