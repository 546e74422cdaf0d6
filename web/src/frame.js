/**
 * @file Decoder of the server's binary geometry frames (protocol version 1,
 * protocol/PROTOCOL.md §7, which is normative). It checks every consistency
 * rule of §7.1 and refuses the frame otherwise. Pure: no DOM, runs in node for
 * the unit tests.
 *
 * Layout (little-endian), 64-byte header then payload:
 *   0 magic "PTRN" · 4 u8 version (1) · 5 u8 kind (0 grid, 1 polygons, 2 profile)
 *   6 u8 encoding (0 f32, 1 q16) · 7 u8 flags (bit0 top corner, bit1 crease present)
 *   8 u32 seq · 12 u16 nx | polygon count · 14 u16 ny | 0 · 16 u32 point count P
 *   20 f32 progress · 24 f32[3] offset · 36 f32[3] scale · 48 f32[4] crease
 *   64 payload: [polygons: count × (u8 side, u8 0, u16 points)] P points
 *   [polygons: P texture coordinates]
 */

export const FRAME_MAGIC = 'PTRN';
export const FRAME_VERSION = 1;
export const HEADER_BYTES = 64;
export const KINDS = ['grid', 'polygons', 'profile'];
export const ENCODINGS = ['f32', 'q16'];
export const SIDES = ['front', 'back', 'beneath'];
/** Limits of PROTOCOL.md §7.1. */
export const MAX_GRID_SIDE = 256;
export const MAX_POLYGONS = 64;
export const MAX_POINTS = 65536;

/** A frame that does not follow the wire format. */
export class FrameError extends Error {
  constructor(message) {
    super(`bad geometry frame: ${message}`);
    this.name = 'FrameError';
  }
}

function toView(data) {
  if (data instanceof ArrayBuffer) return new DataView(data);
  if (ArrayBuffer.isView(data)) return new DataView(data.buffer, data.byteOffset, data.byteLength);
  throw new FrameError('expected an ArrayBuffer or a typed array');
}

/**
 * Decodes one binary frame.
 * @param {ArrayBuffer|ArrayBufferView} data
 * @returns {{version:number, kind:'grid'|'polygons'|'profile', encoding:'f32'|'q16',
 *   topCorner:boolean, seq:number, nx:number, ny:number, pointCount:number,
 *   progress:number, offset:number[], scale:number[],
 *   crease:null|{from:number[], to:number[]},
 *   positions:Float32Array, polygons:{side:string, start:number, count:number}[],
 *   uvs:Float32Array|null}}
 *   positions holds 3·P floats in metres; polygons (kind polygons only) index
 *   into positions/uvs by point; uvs holds 2·P floats (polygons only).
 * @throws {FrameError} with a message naming what is wrong.
 */
export function decodeFrame(data) {
  const v = toView(data);
  if (v.byteLength < HEADER_BYTES) {
    throw new FrameError(`${v.byteLength} bytes is shorter than the ${HEADER_BYTES}-byte header`);
  }
  const magic = String.fromCharCode(v.getUint8(0), v.getUint8(1), v.getUint8(2), v.getUint8(3));
  if (magic !== FRAME_MAGIC) throw new FrameError(`magic is ${JSON.stringify(magic)}, expected "PTRN"`);
  const version = v.getUint8(4);
  if (version !== FRAME_VERSION) throw new FrameError(`unsupported version ${version} (this viewer reads ${FRAME_VERSION})`);
  const kindCode = v.getUint8(5);
  const kind = KINDS[kindCode];
  if (!kind) throw new FrameError(`unknown kind ${kindCode}`);
  const encCode = v.getUint8(6);
  const encoding = ENCODINGS[encCode];
  if (!encoding) throw new FrameError(`unknown encoding ${encCode}`);
  const flags = v.getUint8(7);
  const seq = v.getUint32(8, true);
  const a = v.getUint16(12, true);
  const b = v.getUint16(14, true);
  const pointCount = v.getUint32(16, true);
  const progress = v.getFloat32(20, true);
  const offset = [0, 1, 2].map((k) => v.getFloat32(24 + 4 * k, true));
  const scale = [0, 1, 2].map((k) => v.getFloat32(36 + 4 * k, true));
  const c = [0, 1, 2, 3].map((k) => v.getFloat32(48 + 4 * k, true));
  for (const x of [progress, ...offset, ...scale, ...c]) {
    if (!Number.isFinite(x)) throw new FrameError('non-finite number in the header');
  }
  if (scale.some((x) => x < 0)) throw new FrameError('negative scale in the header');
  if (encoding === 'f32' && (offset.some((x) => x !== 0) || scale.some((x) => x !== 1))) {
    throw new FrameError('an f32 frame must carry offset 0 and scale 1');
  }
  if (pointCount > MAX_POINTS) throw new FrameError(`${pointCount} points is more than ${MAX_POINTS}`);

  let nx = 0;
  let ny = 0;
  let polygonCount = 0;
  if (kind === 'polygons') {
    polygonCount = a;
    if (polygonCount > MAX_POLYGONS) throw new FrameError(`${polygonCount} polygons is more than ${MAX_POLYGONS}`);
    if (b !== 0) throw new FrameError(`polygon frame with ${b} in the ny field (must be 0)`);
  } else {
    nx = a;
    ny = b;
    if (nx < 2 || ny < 2) throw new FrameError(`grid ${nx}x${ny} is smaller than 2x2`);
    if (nx > MAX_GRID_SIDE || ny > MAX_GRID_SIDE) throw new FrameError(`grid ${nx}x${ny} has a side over ${MAX_GRID_SIDE}`);
    const expected = kind === 'grid' ? nx * ny : nx;
    if (pointCount !== expected) {
      throw new FrameError(`${kind} ${nx}x${ny} needs ${expected} points, header says ${pointCount}`);
    }
  }

  const pointBytes = encoding === 'f32' ? 12 : 6;
  const uvBytes = encoding === 'f32' ? 8 : 4;
  const tableBytes = 4 * polygonCount;
  const expectedBytes =
    HEADER_BYTES + tableBytes + pointCount * pointBytes + (kind === 'polygons' ? pointCount * uvBytes : 0);
  if (v.byteLength !== expectedBytes) {
    throw new FrameError(`${kind} frame of ${pointCount} points (${encoding}) must be ${expectedBytes} bytes, got ${v.byteLength}`);
  }

  const polygons = [];
  if (kind === 'polygons') {
    let start = 0;
    for (let k = 0; k < polygonCount; ++k) {
      const sideCode = v.getUint8(HEADER_BYTES + 4 * k);
      const side = SIDES[sideCode];
      if (!side) throw new FrameError(`polygon ${k} has unknown side ${sideCode}`);
      const count = v.getUint16(HEADER_BYTES + 4 * k + 2, true);
      polygons.push({ side, start, count });
      start += count;
    }
    if (start !== pointCount) {
      throw new FrameError(`polygon table sums to ${start} points, header says ${pointCount}`);
    }
  }

  let at = HEADER_BYTES + tableBytes;
  const positions = new Float32Array(3 * pointCount);
  if (encoding === 'f32') {
    for (let k = 0; k < 3 * pointCount; ++k, at += 4) {
      const x = v.getFloat32(at, true);
      if (!Number.isFinite(x)) throw new FrameError(`point ${Math.floor(k / 3)} is not finite`);
      positions[k] = x;
    }
  } else {
    for (let p = 0; p < pointCount; ++p) {
      for (let axis = 0; axis < 3; ++axis, at += 2) {
        positions[3 * p + axis] = offset[axis] + scale[axis] * v.getUint16(at, true);
      }
    }
  }

  let uvs = null;
  if (kind === 'polygons') {
    uvs = new Float32Array(2 * pointCount);
    for (let k = 0; k < 2 * pointCount; ++k) {
      if (encoding === 'f32') {
        const x = v.getFloat32(at, true);
        if (!Number.isFinite(x)) throw new FrameError(`texture coordinate ${Math.floor(k / 2)} is not finite`);
        uvs[k] = x;
        at += 4;
      } else {
        uvs[k] = v.getUint16(at, true) / 65535;
        at += 2;
      }
    }
  }

  const crease = flags & 2 ? { from: [c[0], c[1]], to: [c[2], c[3]] } : null;
  return {
    version, kind, encoding, topCorner: (flags & 1) !== 0, seq, nx, ny, pointCount,
    // progress is 0..1 by the protocol; clamped so that a rounding slip cannot
    // push the viewer's state outside it.
    progress: Math.min(1, Math.max(0, progress)), offset, scale, crease, positions, polygons, uvs,
  };
}

/**
 * True when grab sequence number @p seq is newer than @p than (u32 serial
 * number arithmetic, RFC 1982: seq may wrap past 2³² − 1, PROTOCOL.md §5.2).
 * Anything is newer than null (nothing drawn yet).
 */
export function isNewerSeq(seq, than) {
  if (than === null || than === undefined) return true;
  const d = (seq - than) >>> 0;
  return d !== 0 && d < 0x80000000;
}

/** The sequence number after @p seq, wrapping at 2³². */
export const nextSeq = (seq) => (seq + 1) >>> 0;

/**
 * Expands a profile frame (the cylinder: one row j = 0 of nx points) to the full
 * grid: vertex (i, j) = (x_i, H·j/(ny−1), z_i).
 * @param {ReturnType<typeof decodeFrame>} frame a frame of kind 'profile'
 * @param {number} height page height H in metres
 * @returns {Float32Array} 3·nx·ny floats in grid order j·nx + i
 */
export function expandProfile(frame, height) {
  const { nx, ny, positions } = frame;
  const out = new Float32Array(3 * nx * ny);
  for (let j = 0; j < ny; ++j) {
    const y = (height * j) / (ny - 1);
    for (let i = 0; i < nx; ++i) {
      const o = 3 * (j * nx + i);
      out[o] = positions[3 * i];
      out[o + 1] = y;
      out[o + 2] = positions[3 * i + 2];
    }
  }
  return out;
}

/**
 * Encodes a frame (the inverse of decodeFrame), for round-trip tests and for
 * test peers that play the server; the tests check decodeFrame against
 * hand-built buffers independently of this function.
 * @param {object} f fields as returned by decodeFrame (positions, uvs in floats)
 * @returns {ArrayBuffer}
 */
export function encodeFrame(f) {
  const kindCode = KINDS.indexOf(f.kind);
  const encCode = ENCODINGS.indexOf(f.encoding);
  const P = f.positions.length / 3;
  const polys = f.polygons ?? [];
  const pointBytes = encCode === 0 ? 12 : 6;
  const uvBytes = encCode === 0 ? 8 : 4;
  const size = HEADER_BYTES + 4 * polys.length + P * pointBytes + (f.kind === 'polygons' ? P * uvBytes : 0);
  const buf = new ArrayBuffer(size);
  const v = new DataView(buf);
  for (let k = 0; k < 4; ++k) v.setUint8(k, FRAME_MAGIC.charCodeAt(k));
  v.setUint8(4, FRAME_VERSION);
  v.setUint8(5, kindCode);
  v.setUint8(6, encCode);
  v.setUint8(7, (f.topCorner ? 1 : 0) | (f.crease ? 2 : 0));
  v.setUint32(8, f.seq >>> 0, true);
  v.setUint16(12, f.kind === 'polygons' ? polys.length : f.nx, true);
  v.setUint16(14, f.kind === 'polygons' ? 0 : f.ny, true);
  v.setUint32(16, P, true);
  v.setFloat32(20, f.progress ?? 0, true);
  const min = [Infinity, Infinity, Infinity];
  const max = [-Infinity, -Infinity, -Infinity];
  for (let p = 0; p < P; ++p) {
    for (let a = 0; a < 3; ++a) {
      min[a] = Math.min(min[a], f.positions[3 * p + a]);
      max[a] = Math.max(max[a], f.positions[3 * p + a]);
    }
  }
  const offset = encCode === 1 ? min : [0, 0, 0];
  const scale = encCode === 1 ? min.map((m, a) => (max[a] > m ? (max[a] - m) / 65535 : 0)) : [1, 1, 1];
  for (let a = 0; a < 3; ++a) {
    v.setFloat32(24 + 4 * a, offset[a], true);
    v.setFloat32(36 + 4 * a, scale[a], true);
  }
  const c = f.crease ? [...f.crease.from, ...f.crease.to] : [0, 0, 0, 0];
  for (let k = 0; k < 4; ++k) v.setFloat32(48 + 4 * k, c[k], true);
  let at = HEADER_BYTES;
  for (const poly of polys) {
    v.setUint8(at, SIDES.indexOf(poly.side));
    v.setUint8(at + 1, 0);
    v.setUint16(at + 2, poly.count, true);
    at += 4;
  }
  for (let p = 0; p < P; ++p) {
    for (let a = 0; a < 3; ++a) {
      const x = f.positions[3 * p + a];
      if (encCode === 0) {
        v.setFloat32(at, x, true);
        at += 4;
      } else {
        const s = Math.fround(scale[a]);
        const q = s > 0 ? Math.round((x - Math.fround(offset[a])) / s) : 0;
        v.setUint16(at, Math.min(65535, Math.max(0, q)), true);
        at += 2;
      }
    }
  }
  if (f.kind === 'polygons') {
    for (let k = 0; k < 2 * P; ++k) {
      if (encCode === 0) {
        v.setFloat32(at, f.uvs[k], true);
        at += 4;
      } else {
        v.setUint16(at, Math.round(Math.min(1, Math.max(0, f.uvs[k])) * 65535), true);
        at += 2;
      }
    }
  }
  return buf;
}
