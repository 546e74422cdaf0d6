// The viewer's own modules against the real server: frames from `pageturn serve`
// (sent over a WebSocket by the npm `ws` peer) decoded by web/src/frame.js, and
// the server's peel2d compared with the browser's port (web/src/peel2d.js), so
// that a page turned offline looks like a page turned live. Skipped, with the
// reason printed, only when the pageturn binary is missing.
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { createRequire } from 'node:module';
import path from 'node:path';
import { decodeFrame, expandProfile } from '../../../web/src/frame.js';
import { peel2dPose, signedArea } from '../../../web/src/peel2d.js';
import { repo, skipReason as skip, freePort, startServer, stopServer } from './harness.mjs';

if (skip) console.log(`# SKIP server-frame tests: ${skip}`);

const W = 0.15;
const H = 0.22;
const pointers = [
  { x: 0.12, y: 0.02, corner: 'bottom' }, { x: 0.04, y: 0.06, corner: 'bottom' },
  { x: -0.06, y: 0.03, corner: 'bottom' }, { x: 0.08, y: 0.17, corner: 'top' },
  { x: 0.3, y: -0.2, corner: 'bottom' }, // outside the reachable region: mapped
];

describe('frames of pageturn serve read by the viewer', { skip }, () => {
  let server;
  let WebSocket;

  before(async () => {
    WebSocket = createRequire(path.join(repo, 'web/package.json'))('ws');
    server = await startServer(await freePort());
  });
  after(() => stopServer(server));

  /** A session: send() JSON, next() the next message (text parsed, binary as Buffer). */
  async function session() {
    const ws = new WebSocket(`ws://127.0.0.1:${server.port}/ws`);
    const queue = [];
    const waiting = [];
    ws.on('message', (data, isBinary) => {
      const m = isBinary ? { binary: data } : { json: JSON.parse(String(data)) };
      if (waiting.length) waiting.shift()(m);
      else queue.push(m);
    });
    await new Promise((resolve, reject) => { ws.once('open', resolve); ws.once('error', reject); });
    return {
      send: (msg) => ws.send(JSON.stringify(msg)),
      next: () => new Promise((resolve, reject) => {
        if (queue.length) return resolve(queue.shift());
        const timer = setTimeout(() => reject(new Error('no message from the server within 10 s')), 10000);
        waiting.push((m) => { clearTimeout(timer); resolve(m); });
      }),
      close: () => ws.close(),
    };
  }

  /** One grab, answered (PROTOCOL.md §3: at most one frame per grab; we wait for each). */
  async function grab(s, seq, p) {
    s.send({ type: 'grab', seq, ...p });
    const m = await s.next();
    assert.ok(m.binary, `a frame for grab ${seq}, got ${JSON.stringify(m.json)}`);
    return decodeFrame(m.binary);
  }

  for (const [model, encoding, kinds] of [['peel2d', 'q16', ['polygons']], ['peel3d', 'q16', ['grid']],
    ['cylinder', 'f32', ['profile', 'grid']], ['cone', 'q16', ['grid']]]) {
    test(`${model} (${encoding}): every frame decodes, answers its grab, keeps the spine on the Y axis`, async () => {
      const s = await session();
      s.send({ type: 'hello', protocol: 1, model, page: { width: W, height: H }, grid: [12, 18], encoding });
      const ready = (await s.next()).json;
      assert.equal(ready.type, 'ready', JSON.stringify(ready));
      assert.equal(ready.model, model);
      const [nx, ny] = ready.grid;
      let seq = 100;
      for (const p of pointers) {
        const f = await grab(s, ++seq, p);
        assert.equal(f.seq, seq);
        assert.ok(kinds.includes(f.kind), `kind ${f.kind}`);
        assert.equal(f.encoding, encoding);
        assert.equal(f.topCorner, p.corner === 'top');
        assert.ok(f.progress >= 0 && f.progress <= 1);
        const pos = f.kind === 'profile' ? expandProfile(f, H) : f.positions;
        const tol = 1e-5;
        for (let k = 0; k < pos.length; k += 3) {
          // A page attached at the spine stays within W of it (PROTOCOL.md §7.3).
          assert.ok(Math.abs(pos[k]) <= W + tol && pos[k + 2] >= -tol && pos[k + 2] <= W + tol, `point ${k / 3}`);
        }
        if (f.kind !== 'polygons') {
          assert.equal(f.nx, nx);
          assert.equal(f.ny, ny);
          for (let j = 0; j < ny; ++j) {
            const o = 3 * j * nx; // vertex (0, j): i runs fastest
            assert.ok(Math.abs(pos[o]) < tol && Math.abs(pos[o + 2]) < tol, `spine vertex ${j} on the Y axis`);
            assert.ok(Math.abs(pos[o + 1] - (H * j) / (ny - 1)) < tol, `spine vertex ${j} at its height`);
          }
        }
      }
      s.close();
    });
  }

  test('the server\'s peel2d and the browser\'s agree (polygons, texture coordinates, crease, progress)', async () => {
    const s = await session();
    s.send({ type: 'hello', model: 'peel2d', page: { width: W, height: H }, encoding: 'f32' });
    assert.equal((await s.next()).json.type, 'ready');
    let seq = 0;
    for (const p of pointers) {
      const f = await grab(s, ++seq, p);
      const local = peel2dPose({ width: W, height: H }, p);
      assert.deepEqual(f.polygons.map((q) => q.side), local.polygons.map((q) => q.side), `sides for ${JSON.stringify(p)}`);
      assert.ok(Math.abs(f.progress - local.progress) < 1e-6);
      assert.equal(!!f.crease, !!local.crease);
      if (f.crease) {
        for (const k of [0, 1]) {
          assert.ok(Math.abs(f.crease.from[k] - local.crease.from[k]) < 1e-6, 'crease from');
          assert.ok(Math.abs(f.crease.to[k] - local.crease.to[k]) < 1e-6, 'crease to');
        }
      }
      f.polygons.forEach((q, n) => {
        const mine = local.polygons[n];
        assert.equal(q.count, mine.points.length);
        const pts = [];
        for (let k = 0; k < q.count; ++k) {
          const i = q.start + k;
          const at = [f.positions[3 * i], f.positions[3 * i + 1], f.positions[3 * i + 2]];
          const uv = [f.uvs[2 * i], f.uvs[2 * i + 1]];
          pts.push(at);
          // Every server point (and its texture coordinate) is one of ours.
          assert.ok(mine.points.some((m, l) => Math.hypot(m[0] - at[0], m[1] - at[1], m[2] - at[2]) < 1e-6 &&
            Math.hypot(mine.uv[l][0] - uv[0], mine.uv[l][1] - uv[1]) < 1e-6), `${q.side} point ${k} of ${JSON.stringify(p)}`);
        }
        const area = signedArea(pts.map((x) => [x[0], x[1]]));
        assert.ok(Math.abs(area - signedArea(mine.points.map((x) => [x[0], x[1]]))) < 1e-6 * W * H, 'same area, same winding');
      });
    }
    s.close();
  });
});
