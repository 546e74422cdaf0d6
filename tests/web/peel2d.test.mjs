// Unit tests of the browser's peel2d (web/src/peel2d.js), the survey's Section 2
// dog-ear: the crease is the perpendicular bisector of CP, the flap is congruent
// to the region it came from (its mirror image across the crease), areas are
// conserved, and the tearing constraint (Fig. 3) holds.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { peel2dPose, peel2dFrame, constrainCorner, signedArea } from '../../web/src/peel2d.js';

const sheet = { width: 0.15, height: 0.22 };
const W = sheet.width;
const H = sheet.height;
const area = (poly) => signedArea(poly.points.map((p) => [p[0], p[1]]));
const dist = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1]);
// Pointers for the triangular (Fig. 2a) and the quadrilateral (Fig. 2b) cases,
// past the spine, and top-corner ones.
const pointers = [
  { x: 0.12, y: 0.02 }, { x: 0.1, y: 0.06 }, { x: 0.03, y: 0.05 }, { x: -0.05, y: 0.04 },
  { x: -0.12, y: 0.01 }, { x: 0.05, y: 0.2 }, { x: 0.08, y: 0.15, corner: 'top' },
  { x: -0.02, y: 0.2, corner: 'top' }, { x: 0.149, y: 0.0005 },
];

test('at rest: one front polygon covering the page, no crease', () => {
  const p = peel2dPose(sheet, { x: W, y: 0 });
  assert.equal(p.polygons.length, 1);
  assert.equal(p.polygons[0].side, 'front');
  assert.ok(Math.abs(area(p.polygons[0]) - W * H) < 1e-12);
  assert.equal(p.crease, null);
  assert.equal(p.progress, 0);
});

for (const ptr of pointers) {
  const name = `${ptr.corner ?? 'bottom'} (${ptr.x}, ${ptr.y})`;
  test(`pointer ${name}: crease is the perpendicular bisector of CP`, () => {
    const p = peel2dPose(sheet, ptr);
    const C = ptr.corner === 'top' ? [W, H] : [W, 0];
    const P = [p.target.x, p.target.y];
    assert.ok(p.crease, 'a crease exists');
    for (const end of [p.crease.from, p.crease.to]) {
      assert.ok(Math.abs(dist(end, C) - dist(end, P)) < 1e-9, 'crease ends are equidistant from C and P');
      assert.ok(end[0] >= -1e-12 && end[0] <= W + 1e-12 && end[1] >= -1e-12 && end[1] <= H + 1e-12, 'on the page');
    }
  });

  test(`pointer ${name}: flap congruent to the revealed region, areas conserved`, () => {
    const p = peel2dPose(sheet, ptr);
    const by = Object.fromEntries(p.polygons.map((q) => [q.side, q]));
    assert.ok(by.back && by.beneath, 'flap and revealed region present');
    // Areas: front + revealed = page; the flap has the revealed region's area.
    const front = by.front ? area(by.front) : 0;
    assert.ok(Math.abs(front + area(by.beneath) - W * H) < 1e-12);
    assert.ok(Math.abs(area(by.back) - area(by.beneath)) < 1e-12);
    for (const q of p.polygons) assert.ok(area(q) > 0, `${q.side} is counter-clockwise`);
    // Every flap vertex is the reflection of its material point across the crease,
    // so all pairwise distances are kept (congruent), and the flap's material
    // points are exactly the revealed polygon's.
    const n = by.back.points.length;
    assert.equal(n, by.beneath.points.length);
    const mat = by.back.uv.map(([u, v]) => [u * W, v * H]);
    const A = p.crease.from;
    const B = p.crease.to;
    for (let k = 0; k < n; ++k) {
      // reflection keeps the distance to both crease ends
      assert.ok(Math.abs(dist(by.back.points[k], A) - dist(mat[k], A)) < 1e-9);
      assert.ok(Math.abs(dist(by.back.points[k], B) - dist(mat[k], B)) < 1e-9);
      for (let l = 0; l < k; ++l) {
        assert.ok(Math.abs(dist(by.back.points[k], by.back.points[l]) - dist(mat[k], mat[l])) < 1e-9);
      }
    }
    const revealed = by.beneath.points.map((q) => [q[0], q[1]]);
    for (const m of mat) assert.ok(revealed.some((r) => dist(r, m) < 1e-9), 'flap material point in the revealed region');
    // The held corner lands on the target.
    const C = ptr.corner === 'top' ? [W, H] : [W, 0];
    const k = mat.findIndex((m) => dist(m, C) < 1e-9);
    assert.ok(k >= 0, 'the corner is on the flap');
    assert.ok(dist(by.back.points[k], [p.target.x, p.target.y]) < 1e-9);
  });
}

test('tearing constraint: the corner stays within W of the spine foot and the diagonal of its head', () => {
  for (const [x, y] of [[-0.3, 0.0], [0.0, 0.5], [0.3, -0.2], [-0.2, -0.3], [0.1, 0.3]]) {
    const c = constrainCorner(W, H, x, y);
    assert.ok(Math.hypot(c.x, c.y) <= W * (1 + 1e-9));
    assert.ok(Math.hypot(c.x, c.y - H) <= Math.hypot(W, H) * (1 + 1e-9));
    assert.equal(c.mapped, true);
  }
  const inside = constrainCorner(W, H, 0.05, 0.05);
  assert.deepEqual([inside.x, inside.y, inside.mapped], [0.05, 0.05, false]);
  assert.throws(() => constrainCorner(W, H, NaN, 0), /finite/);
});

test('fully turned: the flap covers the left page, progress 1', () => {
  const p = peel2dPose(sheet, { x: -W, y: 0 });
  assert.equal(p.progress, 1);
  const back = p.polygons.find((q) => q.side === 'back');
  for (const q of back.points) assert.ok(q[0] <= 1e-12 && q[0] >= -W - 1e-12);
  assert.ok(Math.abs(area(back) - W * H) < 1e-12);
});

test('peel2dFrame flattens the pose into the decoded-frame shape', () => {
  const f = peel2dFrame(sheet, { x: 0.05, y: 0.04 }, 12);
  assert.equal(f.kind, 'polygons');
  assert.equal(f.seq, 12);
  assert.equal(f.positions.length, 3 * f.pointCount);
  assert.equal(f.uvs.length, 2 * f.pointCount);
  assert.equal(f.polygons.reduce((n, p) => n + p.count, 0), f.pointCount);
  assert.deepEqual(f.polygons.map((p) => p.side), ['front', 'back', 'beneath']);
});
