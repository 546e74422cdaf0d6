// Unit tests of the viewer's frame decoder (web/src/frame.js) against byte
// buffers built by hand from the wire format (protocol/PROTOCOL.md, §7).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { decodeFrame, encodeFrame, expandProfile, FrameError, isNewerSeq, nextSeq } from '../../web/src/frame.js';

/** A 64-byte header written field by field at the offsets of the spec. */
function header({ kind, encoding, flags = 0, seq = 0, a, b, points, progress = 0,
  offset = [0, 0, 0], scale = [1, 1, 1], crease = [0, 0, 0, 0] }, payloadBytes) {
  const buf = new ArrayBuffer(64 + payloadBytes);
  const v = new DataView(buf);
  [0x50, 0x54, 0x52, 0x4e].forEach((c, k) => v.setUint8(k, c));
  v.setUint8(4, 1);
  v.setUint8(5, kind);
  v.setUint8(6, encoding);
  v.setUint8(7, flags);
  v.setUint32(8, seq, true);
  v.setUint16(12, a, true);
  v.setUint16(14, b, true);
  v.setUint32(16, points, true);
  v.setFloat32(20, progress, true);
  offset.forEach((x, k) => v.setFloat32(24 + 4 * k, x, true));
  scale.forEach((x, k) => v.setFloat32(36 + 4 * k, x, true));
  crease.forEach((x, k) => v.setFloat32(48 + 4 * k, x, true));
  return { buf, v };
}

test('grid f32: header fields and positions in grid order', () => {
  const pts = [[0, 0, 0], [0.15, 0, 0.01], [0, 0.22, 0], [0.15, 0.22, 0.02]];
  const { buf, v } = header({ kind: 0, encoding: 0, seq: 17, a: 2, b: 2, points: 4, progress: 0.25 }, 4 * 12);
  pts.flat().forEach((x, k) => v.setFloat32(64 + 4 * k, x, true));
  const f = decodeFrame(buf);
  assert.equal(f.kind, 'grid');
  assert.equal(f.encoding, 'f32');
  assert.equal(f.seq, 17);
  assert.equal(f.nx, 2);
  assert.equal(f.ny, 2);
  assert.equal(f.pointCount, 4);
  assert.equal(f.topCorner, false);
  assert.equal(f.crease, null);
  assert.ok(Math.abs(f.progress - 0.25) < 1e-7);
  pts.flat().forEach((x, k) => assert.ok(Math.abs(f.positions[k] - x) < 1e-7, `coordinate ${k}`));
});

test('grid q16: value = offset + scale * q, per axis; top-corner flag and crease', () => {
  const offset = [0.01, 0.02, 0];
  const scale = [0.15 / 65535, 0.22 / 65535, 0];
  const qs = [[0, 0, 0], [65535, 0, 7], [0, 65535, 0], [32768, 65535, 0]];
  const { buf, v } = header({ kind: 0, encoding: 1, flags: 3, seq: 4000000000, a: 2, b: 2, points: 4,
    offset, scale, crease: [0.1, 0, 0.15, 0.05] }, 4 * 6);
  qs.flat().forEach((q, k) => v.setUint16(64 + 2 * k, q, true));
  const f = decodeFrame(new Uint8Array(buf)); // typed arrays are accepted too
  assert.equal(f.seq, 4000000000);
  assert.equal(f.topCorner, true);
  assert.deepEqual(f.crease.from.map((x) => +x.toFixed(6)), [0.1, 0]);
  assert.deepEqual(f.crease.to.map((x) => +x.toFixed(6)), [0.15, 0.05]);
  for (let p = 0; p < 4; ++p) {
    for (let a = 0; a < 3; ++a) {
      const want = Math.fround(offset[a]) + Math.fround(scale[a]) * qs[p][a];
      assert.ok(Math.abs(f.positions[3 * p + a] - want) < 1e-7, `point ${p} axis ${a}`);
    }
  }
  // scale 0 on z: every z is the offset whatever q says.
  assert.equal(f.positions[3 * 1 + 2], 0);
  assert.ok(Math.abs(f.positions[3] - 0.16) < 1e-6);
});

test('polygons q16: table, points, then texture coordinates q/65535', () => {
  // A front quad (4 points) and a back triangle (3 points).
  const P = 7;
  const { buf, v } = header({ kind: 1, encoding: 1, flags: 2, seq: 5, a: 2, b: 0, points: P,
    offset: [0, 0, 0], scale: [1 / 65535, 1 / 65535, 0] }, 2 * 4 + P * 6 + P * 4);
  v.setUint8(64, 0); v.setUint8(65, 0); v.setUint16(66, 4, true);
  v.setUint8(68, 1); v.setUint8(69, 0); v.setUint16(70, 3, true);
  for (let p = 0; p < P; ++p) {
    v.setUint16(72 + 6 * p, 1000 * p, true);
    v.setUint16(72 + 6 * p + 2, 2000 * p, true);
    v.setUint16(72 + 6 * p + 4, 0, true);
  }
  const uvAt = 72 + 6 * P;
  for (let p = 0; p < P; ++p) {
    v.setUint16(uvAt + 4 * p, 65535, true);
    v.setUint16(uvAt + 4 * p + 2, 9362 * p, true);
  }
  const f = decodeFrame(buf);
  assert.equal(f.kind, 'polygons');
  assert.deepEqual(f.polygons, [{ side: 'front', start: 0, count: 4 }, { side: 'back', start: 4, count: 3 }]);
  assert.ok(Math.abs(f.positions[3 * 6] - 6000 / 65535) < 1e-7);
  assert.ok(Math.abs(f.positions[3 * 6 + 1] - 12000 / 65535) < 1e-7);
  assert.equal(f.uvs[0], 1);
  assert.ok(Math.abs(f.uvs[2 * 6 + 1] - (9362 * 6) / 65535) < 1e-7);
});

test('polygons f32 with a beneath polygon: uv as f32 pairs', () => {
  const P = 3;
  const { buf, v } = header({ kind: 1, encoding: 0, a: 1, b: 0, points: P }, 4 + P * 12 + P * 8);
  v.setUint8(64, 2); v.setUint16(66, 3, true);
  [0.1, 0, 0, 0.15, 0, 0, 0.15, 0.05, 0].forEach((x, k) => v.setFloat32(68 + 4 * k, x, true));
  [0.6, 0, 1, 0, 1, 0.25].forEach((x, k) => v.setFloat32(68 + 36 + 4 * k, x, true));
  const f = decodeFrame(buf);
  assert.equal(f.polygons[0].side, 'beneath');
  assert.ok(Math.abs(f.uvs[5] - 0.25) < 1e-7);
  assert.ok(Math.abs(f.positions[7] - 0.05) < 1e-7);
});

test('profile: nx points, expanded to the grid with y = H j/(ny-1)', () => {
  const { buf, v } = header({ kind: 2, encoding: 0, a: 3, b: 4, points: 3 }, 3 * 12);
  [0, 0, 0, 0.07, 0, 0.03, 0.1, 0, 0.08].forEach((x, k) => v.setFloat32(64 + 4 * k, x, true));
  const f = decodeFrame(buf);
  assert.equal(f.kind, 'profile');
  const g = expandProfile(f, 0.22);
  assert.equal(g.length, 3 * 12);
  const at = (i, j) => Array.from(g.slice(3 * (j * 3 + i), 3 * (j * 3 + i) + 3));
  assert.ok(Math.abs(at(2, 3)[0] - 0.1) < 1e-7);
  assert.ok(Math.abs(at(2, 3)[1] - 0.22) < 1e-7);
  assert.ok(Math.abs(at(1, 1)[1] - 0.22 / 3) < 1e-7);
  assert.ok(Math.abs(at(1, 2)[2] - 0.03) < 1e-7);
});

test('encodeFrame round-trips through decodeFrame within the q16 error bound', () => {
  const positions = Float32Array.from({ length: 3 * 12 }, (_, k) => ((k * 7919) % 101) / 500);
  const f = decodeFrame(encodeFrame({ kind: 'grid', encoding: 'q16', seq: 9, nx: 3, ny: 4, positions, progress: 0.5 }));
  for (let k = 0; k < positions.length; ++k) {
    assert.ok(Math.abs(f.positions[k] - positions[k]) <= (0.2 / 65535) * 0.51 + 1e-7, `value ${k}`);
  }
});

test('malformed frames are refused with a message naming the problem', () => {
  const good = () => {
    const { buf, v } = header({ kind: 0, encoding: 0, a: 2, b: 2, points: 4 }, 48);
    return { buf, v };
  };
  const cases = [
    [(b) => new Uint8Array(b.buf, 0, 30), /shorter than the 64-byte header/],
    [(b) => { b.v.setUint8(0, 0x51); return b.buf; }, /magic/],
    [(b) => { b.v.setUint8(4, 2); return b.buf; }, /unsupported version 2/],
    [(b) => { b.v.setUint8(5, 9); return b.buf; }, /unknown kind 9/],
    [(b) => { b.v.setUint8(6, 4); return b.buf; }, /unknown encoding 4/],
    [(b) => { b.v.setUint32(16, 5, true); return b.buf; }, /needs 4 points, header says 5/],
    [(b) => b.buf.slice(0, 100), /must be 112 bytes, got 100/],
    [(b) => { b.v.setFloat32(64, NaN, true); return b.buf; }, /not finite/],
    [(b) => { b.v.setFloat32(20, Infinity, true); return b.buf; }, /non-finite number in the header/],
    [(b) => { b.v.setUint16(12, 1, true); b.v.setUint32(16, 1, true); return b.buf; }, /smaller than 2x2/],
    [(b) => { b.v.setUint16(12, 257, true); b.v.setUint32(16, 514, true); return b.buf; }, /side over 256/],
    [(b) => { b.v.setFloat32(36, 2, true); return b.buf; }, /f32 frame must carry offset 0 and scale 1/],
    [(b) => { b.v.setFloat32(28, 0.5, true); return b.buf; }, /f32 frame must carry offset 0 and scale 1/],
    [(b) => { b.v.setUint8(6, 1); b.v.setFloat32(40, -1, true); return b.buf; }, /negative scale/],
  ];
  for (const [mutate, message] of cases) {
    assert.throws(() => decodeFrame(mutate(good())), (e) => e instanceof FrameError && message.test(e.message), String(message));
  }
  assert.throws(() => decodeFrame('PTRN'), FrameError);
  const many = header({ kind: 1, encoding: 1, a: 65, b: 0, points: 0 }, 4 * 65);
  assert.throws(() => decodeFrame(many.buf), /65 polygons is more than 64/);
  // A polygon table that does not add up.
  const { buf, v } = header({ kind: 1, encoding: 1, a: 1, b: 0, points: 3 }, 4 + 18 + 12);
  v.setUint16(66, 4, true);
  assert.throws(() => decodeFrame(buf), /table sums to 4 points, header says 3/);
  v.setUint16(66, 3, true);
  v.setUint8(64, 3);
  assert.throws(() => decodeFrame(buf), /unknown side 3/);
});

/** Bytes from the hex dumps of PROTOCOL.md (whitespace-separated pairs). */
const hex = (text) => Uint8Array.from(text.trim().split(/\s+/), (h) => parseInt(h, 16));

test('PROTOCOL.md §7.4: the 2 x 2 q16 grid at rest, seq 7', () => {
  const f = decodeFrame(hex(`
    50 54 52 4e 01 00 01 00 07 00 00 00 02 00 02 00
    04 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00
    00 00 00 00 34 9a 19 36 90 48 61 36 00 00 00 00
    00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00
    00 00 00 00 00 00 ff ff 00 00 00 00 00 00 ff ff
    00 00 ff ff ff ff 00 00`));
  assert.deepEqual([f.kind, f.encoding, f.seq, f.nx, f.ny, f.pointCount, f.progress, f.crease], ['grid', 'q16', 7, 2, 2, 4, 0, null]);
  const want = [[0, 0, 0], [0.15, 0, 0], [0, 0.22, 0], [0.15, 0.22, 0]];
  want.flat().forEach((x, k) => assert.ok(Math.abs(f.positions[k] - x) < 2e-7, `coordinate ${k}: ${f.positions[k]}`));
});

test('PROTOCOL.md §7.5: peel2d at rest, f32, seq 1', () => {
  const f = decodeFrame(hex(`
    50 54 52 4e 01 01 00 00 01 00 00 00 01 00 00 00
    04 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00
    00 00 00 00 00 00 80 3f 00 00 80 3f 00 00 80 3f
    00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00
    00 00 04 00
    00 00 00 00 00 00 00 00 00 00 00 00
    9a 99 19 3e 00 00 00 00 00 00 00 00
    9a 99 19 3e ae 47 61 3e 00 00 00 00
    00 00 00 00 ae 47 61 3e 00 00 00 00
    00 00 00 00 00 00 00 00
    00 00 80 3f 00 00 00 00
    00 00 80 3f 00 00 80 3f
    00 00 00 00 00 00 80 3f`));
  assert.equal(f.kind, 'polygons');
  assert.equal(f.seq, 1);
  assert.deepEqual(f.polygons, [{ side: 'front', start: 0, count: 4 }]);
  assert.deepEqual(Array.from(f.uvs), [0, 0, 1, 0, 1, 1, 0, 1]);
  assert.deepEqual(Array.from(f.positions), [0, 0, 0, 0.15, 0, 0, 0.15, 0.22, 0, 0, 0.22, 0].map(Math.fround));
});

test('sequence numbers: newer by u32 serial arithmetic, wrapping allowed', () => {
  assert.equal(isNewerSeq(5, null), true);
  assert.equal(isNewerSeq(6, 5), true);
  assert.equal(isNewerSeq(5, 5), false);
  assert.equal(isNewerSeq(4, 5), false);
  assert.equal(nextSeq(0xffffffff), 0);
  assert.equal(isNewerSeq(0, 0xffffffff), true, 'after the wrap');
  assert.equal(isNewerSeq(0xffffffff, 2), false, 'before the wrap');
  assert.equal(isNewerSeq(0x7fffffff, 0), true);
  assert.equal(isNewerSeq(0x80000001, 0), false);
});
