// The viewer's input helpers (web/src/gestures.js): the release velocity over
// the last tenth of a second, what a released drag does (position, or a flick
// either way), and the per-second rates `stats` reports.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { MotionTrail, releaseTurn, RateMeter, TapTracker, FLICK_SPEED } from '../../web/src/gestures.js';

test('the release velocity spans the last window of motion and vanishes after a rest', () => {
  const trail = new MotionTrail(100);
  // Slow first, then 1 m/s along −x for the last 120 ms.
  for (let t = 0; t <= 300; t += 10) trail.add(t, 0.15 - (t < 180 ? 0.0001 * t : 0.018 + 0.001 * (t - 180)), 0);
  const v = trail.velocity(300);
  assert.ok(Math.abs(v.x + 1) < 1e-9, `vx = ${v.x}`);
  assert.equal(v.y, 0);
  assert.deepEqual(trail.velocity(401), { x: 0, y: 0 }, 'a pointer at rest for longer than the window');
  assert.ok(trail.samples.length <= 12, `kept ${trail.samples.length} samples`);
  const one = new MotionTrail();
  one.add(0, 1, 1);
  assert.deepEqual(one.velocity(0), { x: 0, y: 0 });
});

test('a drag completes past the spine, falls back short of it, and a flick overrides both', () => {
  const W = 0.15;
  assert.deepEqual(releaseTurn(-0.01, 0, W), { complete: true, speed: 1 });
  assert.deepEqual(releaseTurn(0.05, 0, W), { complete: false, speed: 1 });
  // Slow motion does not decide.
  assert.equal(releaseTurn(0.05, -0.5 * FLICK_SPEED * W, W).complete, false);
  // A flick towards the spine completes from short of it, and away falls back from past it.
  const flick = releaseTurn(0.1, -2 * FLICK_SPEED * W, W);
  assert.equal(flick.complete, true);
  assert.ok(flick.speed > 1.9 && flick.speed <= 3);
  assert.equal(releaseTurn(-0.05, 2 * FLICK_SPEED * W, W).complete, false);
  assert.equal(releaseTurn(0.1, -100 * W, W).speed, 3, 'the animation speeds up at most 3×');
});

test('the rate meter counts the events of the last second', () => {
  const m = new RateMeter(1000);
  for (let t = 0; t < 2000; t += 20) m.tick(t); // 50 a second
  assert.equal(m.perSecond(1990), 50);
  assert.equal(m.perSecond(3500), 0);
});

test('two taps close in time and place are a double tap, used up once; anything else single', () => {
  const taps = new TapTracker(300, 30);
  assert.equal(taps.tap(0, 100, 100), 'single');
  assert.equal(taps.tap(250, 110, 95), 'double');
  assert.equal(taps.tap(400, 110, 95), 'single', 'a third tap starts a new pair');
  assert.equal(taps.tap(800, 110, 95), 'single', 'too late');
  assert.equal(taps.tap(900, 200, 95), 'single', 'too far');
  taps.forget();
  assert.equal(taps.tap(950, 200, 95), 'single', 'forgotten');
  assert.equal(taps.tap(900, 200, 95), 'single', 'a clock that went back is no pair');
});
