// Browser tests of the book viewer in real headless Chromium (Debian's
// /usr/bin/chromium driven by playwright-core), against the real server
// (`pageturn serve --web-root web`) that the test starts and stops itself.
// Skipped, with the reason printed, only when the pageturn binary is missing.
// Mid-turn screenshots of every model go to artifacts/ (gitignored).
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { readPng, changedFraction } from './png.mjs';
import { repo, skipReason as skip, freePort, sleep, startServer, stopServer, launchChromium } from './harness.mjs';

const artifacts = path.join(repo, 'artifacts');
const W = 0.15; // the demo's page: 1500 × 2200 canvas units → 0.15 × 0.22 m
const H = 0.22;

if (skip) console.log(`# SKIP browser tests: ${skip}`);

describe('the book viewer in headless Chromium against pageturn serve', { skip }, () => {
  let browser;
  let server;
  let port;
  let context;
  let page;
  const errors = [];

  /** The element's state, read in the page. */
  const state = () => page.evaluate(() => {
    const b = document.querySelector('page-turn-book');
    const r = b.shadowRoot;
    return { spread: b.spread, spreads: b.spreadCount, stats: { ...b.stats }, connection: b.connectionState,
      pagesText: r.querySelector('.pages').textContent, status: r.querySelector('.status').textContent,
      direction: b.book?.direction, model: r.querySelector('select.model').value };
  });

  const corner = (x, y) => page.evaluate(([x, y]) => document.querySelector('page-turn-book').clientPointOf(x, y), [x, y]);

  /** Drags from book point a to b in @p steps pointer moves; keeps the button down unless release. */
  async function drag(a, b, { steps = 24, release = true } = {}) {
    const p = await corner(a.x, a.y);
    const q = await corner(b.x, b.y);
    await page.mouse.move(p.x, p.y);
    await page.mouse.down();
    for (let k = 1; k <= steps; ++k) {
      await page.mouse.move(p.x + ((q.x - p.x) * k) / steps, p.y + ((q.y - p.y) * k) / steps);
      await sleep(16);
    }
    if (release) await page.mouse.up();
  }

  async function waitTurnEnd() {
    await page.waitForFunction(() => { const b = document.querySelector('page-turn-book'); return b && !b.turn; }, null, { timeout: 10000 });
  }

  // A screenshot of the book element (page.screenshot with a clip: a locator
  // screenshot waits for the page to settle, which is slow under SwiftShader).
  const png = async () => page.screenshot({ clip: await page.locator('page-turn-book').boundingBox() });
  const screenshot = async () => readPng(await png());

  async function openDemo(manifest) {
    await page.goto(`http://127.0.0.1:${port}/`);
    await page.waitForFunction(() => document.querySelector('page-turn-book')?.book, null, { timeout: 15000 });
    if (manifest) {
      await page.evaluate((m) => document.querySelector('page-turn-book').setAttribute('manifest', m), manifest);
      await page.waitForFunction((m) => document.querySelector('page-turn-book').book?.title?.includes(m), 'right to left', { timeout: 15000 });
    }
    await page.waitForFunction(() => document.querySelector('page-turn-book').connectionState === 'ready', null, { timeout: 15000 });
    await sleep(400); // the first textures
  }

  before(async () => {
    mkdirSync(artifacts, { recursive: true });
    port = await freePort();
    server = await startServer(port);
    browser = await launchChromium({ width: 900, height: 640 });
    context = browser.context;
    page = await context.newPage();
    page.on('pageerror', (e) => errors.push(e.message));
  });

  after(async () => {
    await browser?.close();
    await stopServer(server);
  });

  test('the demo loads: a IIIF 3.0 book, the first page alone, connected live', async () => {
    await openDemo();
    const s = await state();
    assert.ok(s.spreads >= 15, `a few dozen pages in spreads, got ${s.spreads}`);
    assert.equal(s.spread, 0);
    assert.match(s.pagesText, /^Page 1 of \d+$/);
    assert.equal(s.connection, 'ready');
    assert.match(s.status, /^Live: cone/);
    // Something was drawn: the screenshot is not one flat colour.
    const shot = await screenshot();
    writeFileSync(path.join(artifacts, 'viewer-demo.png'), await png());
    const blank = { ...shot, rgba: shot.rgba.map((_, k) => shot.rgba[k % 4]) };
    assert.ok(changedFraction(shot, blank) > 0.2, 'the book is drawn');
    // Lazy loading: only the current spread and its neighbours have textures.
    const loaded = await page.evaluate(() => document.querySelector('page-turn-book').store.entries.size);
    assert.ok(loaded >= 1 && loaded <= 10, `textures held: ${loaded} of the book's ${s.spreads} spreads`);
    assert.deepEqual(errors, []);
  });

  test('dragging the bottom corner sends grabs, receives frames and changes the canvas', async () => {
    await openDemo();
    const start = await state();
    const still = await screenshot();
    await drag({ x: W - 0.002, y: 0.002 }, { x: 0.04, y: 0.05 }, { release: false });
    await page.waitForFunction((n) => document.querySelector('page-turn-book').stats.framesDrawn > n + 5, start.stats.framesDrawn, { timeout: 10000 });
    const during = await screenshot();
    const s = await state();
    const grabs = s.stats.grabsSent - start.stats.grabsSent;
    const frames = s.stats.framesReceived - start.stats.framesReceived;
    console.log(`# drag: ${grabs} grabs sent, ${frames} frames received, ${s.stats.framesDrawn - start.stats.framesDrawn} drawn, ${s.stats.framesDropped} dropped as stale`);
    assert.ok(grabs >= 20, `grabs sent: ${grabs}`);
    assert.ok(frames >= 5, `frames received: ${frames}`);
    assert.equal(s.stats.localPoses, start.stats.localPoses, 'no local poses while connected');
    const changed = changedFraction(still, during);
    console.log(`# drag: ${(100 * changed).toFixed(1)} % of the book's pixels changed`);
    assert.ok(changed > 0.03, `the canvas changed while dragging (${changed})`);
    // A frame older than the newest drawn (as from a reordering proxy) is dropped.
    const dropped = await page.evaluate(() => {
      const b = document.querySelector('page-turn-book');
      const drawn = b.stats.framesDrawn;
      const dropped0 = b.stats.framesDropped;
      b.connection.dispatchEvent(new CustomEvent('frame', { detail: { seq: 1, kind: 'grid', nx: 2, ny: 2, positions: new Float32Array(12) } }));
      return { drawn: b.stats.framesDrawn - drawn, dropped: b.stats.framesDropped - dropped0 };
    });
    assert.deepEqual(dropped, { drawn: 0, dropped: 1 });
    await page.mouse.up();
    await waitTurnEnd();
    assert.equal((await state()).spread, 0, 'released short of the spine: the page falls back');
  });

  test('a completed turn advances the page number', async () => {
    await openDemo();
    await drag({ x: W - 0.002, y: 0.002 }, { x: -0.09, y: 0.03 });
    await waitTurnEnd();
    const s = await state();
    assert.equal(s.spread, 1);
    assert.match(s.pagesText, /^Pages 2–3 of \d+$/);
  });

  /**
   * Synthetic pointer events straight at the canvas (not aligned to frames, as
   * other browsers' or scripted input need not be): a press at book point
   * @p from, then @p frames animation frames each with @p perFrame moves along
   * to @p to, then (with @p release) the release at once. Returns the
   * animation frames counted meanwhile and the grabs sent.
   */
  const burstDrag = (from, to, { frames = 30, perFrame = 5, release = true, rest = 0, busyMs = 0 } = {}) => page.evaluate(
    async ([from, to, frames, perFrame, release, rest, busyMs]) => {
      const b = document.querySelector('page-turn-book');
      const canvas = b.shadowRoot.querySelector('canvas');
      const send = (type, p) => canvas.dispatchEvent(new PointerEvent(type, {
        clientX: p.x, clientY: p.y, pointerId: 41, pointerType: 'mouse', button: 0, buttons: 1, bubbles: true, composed: true,
      }));
      const a = b.clientPointOf(from.x, from.y);
      const c = b.clientPointOf(to.x, to.y);
      const grabs0 = b.stats.grabsSent;
      let counted = 0;
      // busyMs: the steps are spaced by waiting on the main thread, so that no
      // frame drawn in between delays them (a flick's timing); else one per frame.
      const frame = busyMs
        ? () => { const until = performance.now() + busyMs; while (performance.now() < until); return Promise.resolve(); }
        : () => new Promise((r) => requestAnimationFrame(() => { ++counted; r(); }));
      send('pointerdown', a);
      await frame();
      for (let f = 1; f <= frames; ++f) {
        for (let k = 1; k <= perFrame; ++k) {
          const u = (f - 1 + k / perFrame) / frames;
          send('pointermove', { x: a.x + (c.x - a.x) * u, y: a.y + (c.y - a.y) * u });
        }
        await frame();
      }
      // The rates while the drag moves (a rest longer than a second empties them).
      const rate = b.stats.grabsPerSecond;
      const fps = b.stats.framesPerSecond;
      // The pointer held still: the same position again, frame after frame. The
      // aim may correct the corner over a few of these frames (at most 6 grabs);
      // the second half of the rest must send none.
      let settled = 0;
      for (let f = 0; f < rest; ++f) {
        if (f === rest >> 1) settled = b.stats.grabsSent;
        send('pointermove', c);
        await frame();
      }
      const restGrabs = rest ? b.stats.grabsSent - settled : 0;
      const grabsBeforeRelease = b.stats.grabsSent - grabs0;
      if (release) send('pointerup', c);
      return { frames: counted, grabs: grabsBeforeRelease, rate, fps, restGrabs };
    }, [from, to, frames, perFrame, release, rest, busyMs]);

  test('a fast drag sends at most one grab per animation frame, and none while the pointer rests', async () => {
    await openDemo();
    const r = await burstDrag({ x: W - 0.002, y: 0.002 }, { x: 0.06, y: 0.04 }, { frames: 30, perFrame: 5, rest: 20, release: false });
    console.log(`# burst drag: ${r.grabs} grabs over ${r.frames} animation frames (150 pointer moves), ` +
      `${r.rate} grabs/s and ${r.fps} frames drawn/s in stats`);
    assert.ok(r.grabs <= 30 + 6 + 1, `grabs ${r.grabs} for 30 frames of moves and the aim's corrections`);
    assert.equal(r.restGrabs, 0, 'no grab while the pointer rests');
    assert.ok(r.grabs <= r.frames + 1, `grabs ${r.grabs} > frames ${r.frames} + 1`);
    assert.ok(r.grabs >= 15, `the drag was posed: ${r.grabs} grabs`);
    assert.ok(r.rate > 0 && r.fps > 0, 'stats report the rates');
    await page.evaluate(() => document.querySelector('page-turn-book').shadowRoot.querySelector('canvas')
      .dispatchEvent(new PointerEvent('pointerup', { pointerId: 41, bubbles: true })));
    await waitTurnEnd();
    assert.equal((await state()).spread, 0, 'a slow release short of the spine falls back');
  });

  test('a flick released short of the spine completes the turn, and a click during a turn queues', async () => {
    await openDemo();
    // 0.4 W in 6 moves 8 ms apart, let go with the corner still over the page:
    // about 8 page widths a second towards the spine.
    await burstDrag({ x: W - 0.002, y: 0.002 }, { x: 0.6 * W, y: 0.01 }, { frames: 6, perFrame: 1, busyMs: 8 });
    await waitTurnEnd();
    assert.equal((await state()).spread, 1, 'the flick turned the page');
    // A click on the right page while a turn animates: its turn follows.
    await page.evaluate(() => document.querySelector('page-turn-book').next());
    const p = await corner(0.9 * W, 0.05);
    await page.mouse.click(p.x, p.y);
    await waitTurnEnd();
    await sleep(50);
    await waitTurnEnd();
    assert.equal((await state()).spread, 3, 'next() and the click during it: two turns');
  });

  test('#page= opens the book there and follows the turns; the page box takes labels and numbers', async () => {
    await page.goto(`http://127.0.0.1:${port}/#page=Fold-out`);
    await page.waitForFunction(() => document.querySelector('page-turn-book')?.book, null, { timeout: 15000 });
    await page.waitForFunction(() => document.querySelector('page-turn-book').connectionState === 'ready', null, { timeout: 15000 });
    let s = await state();
    assert.match(s.pagesText, /Fold-out/, s.pagesText);
    assert.equal(await page.evaluate(() => location.hash), '#page=Fold-out', 'a page of the spread shown: kept');
    const entries = await page.evaluate(() => history.length);
    await page.evaluate(() => document.querySelector('page-turn-book').next());
    await waitTurnEnd();
    s = await state();
    const hash = await page.evaluate(() => location.hash);
    assert.equal(hash, `#page=${s.pagesText.match(/^Pages (\S+?)–/)[1]}`, `${hash} for ${s.pagesText}`);
    assert.equal(await page.evaluate(() => history.length), entries, 'a turn adds no history entry');
    // A fragment changed by the reader.
    await page.evaluate(() => { location.hash = '#page=3'; });
    await page.waitForFunction(() => document.querySelector('page-turn-book').pages.includes(2), null, { timeout: 5000 });
    // The page box: a label, a number, and a page the book does not have.
    const box = page.locator('page-turn-book').locator('input.goto');
    await box.fill('20');
    await box.press('Enter');
    await page.waitForFunction(() => document.querySelector('page-turn-book').pages.includes(20), null, { timeout: 5000 });
    assert.equal(await page.evaluate(() => location.hash), '#page=20');
    await box.fill('nowhere');
    await box.press('Enter');
    assert.equal(await box.getAttribute('aria-invalid'), 'true');
    assert.match((await state()).status, /No page “nowhere”/);
    // The arrow keys in the box move its caret, not the book.
    const spread = (await state()).spread;
    await box.press('ArrowRight');
    await sleep(300);
    assert.equal((await state()).spread, spread);
    // The table of contents: the demo's ranges, a chapter chosen.
    const contents = page.locator('page-turn-book').locator('select.contents');
    assert.equal(await contents.isVisible(), true);
    const labels = await contents.locator('option').allTextContents();
    assert.deepEqual(labels.map((l) => l.trim()), ['Contents…', 'Title page', 'Chapter 1', 'Chapter 2', 'Chapter 3',
      'Fold-out: a map', 'Chapter 4', 'Chapter 5', 'Chapter 6']);
    await contents.selectOption({ label: 'Chapter 4' });
    await page.waitForFunction(() => document.querySelector('page-turn-book').pages.includes(20), null, { timeout: 5000 });
    assert.equal(await page.evaluate(() => location.hash), '#page=20', 'Chapter 4 begins on page 20');
    await page.screenshot({ path: path.join(artifacts, 'viewer-contents.png') });
    // The count at the end of the book.
    await page.evaluate(() => document.querySelector('page-turn-book').goTo(1e9));
    s = await state();
    assert.match(s.pagesText, /^Pages 35–36 \(36–37 of 37\)$/);
    await page.screenshot({ path: path.join(artifacts, 'viewer-navigation-end.png') });
  });

  test('the held corner is drawn under the pointer: every live model, both corners, both directions', async () => {
    await openDemo();
    await page.evaluate(() => document.querySelector('page-turn-book').goTo(3));
    await sleep(300);
    const models = await page.evaluate(() => document.querySelector('page-turn-book').connection.ready.models);
    const far = [];
    for (const model of models) {
      await page.evaluate((m) => document.querySelector('page-turn-book').setAttribute('model', m), model);
      await page.waitForFunction((m) => document.querySelector('page-turn-book').serverModel === m, model, { timeout: 10000 });
      for (const dir of [1, -1]) {
        for (const top of [false, true]) {
          const a = await corner(dir * W, top ? H : 0);
          const b = await corner(dir * 0.25 * W, top ? 0.8 * H : 0.2 * H);
          await page.mouse.move(a.x, a.y);
          await page.mouse.down();
          for (let k = 1; k <= 12; ++k) {
            await page.mouse.move(a.x + ((b.x - a.x) * k) / 12, a.y + ((b.y - a.y) * k) / 12);
            await sleep(16);
          }
          // The newest grab drawn, and the aim's corrections settled.
          await page.waitForFunction(() => {
            const e = document.querySelector('page-turn-book');
            return e.turn?.drawn && e.drawnSeq === e.turn.lastSeq && !e.pendingMove;
          }, null, { timeout: 5000 });
          await sleep(250);
          const c = await page.evaluate(() => document.querySelector('page-turn-book').heldCornerClient());
          const d = Math.hypot(c.x - b.x, c.y - b.y);
          console.log(`# held corner: ${model} ${dir > 0 ? 'forward' : 'backward'} ${top ? 'top' : 'bottom'}: ${d.toFixed(1)} px from the pointer`);
          if (model === 'peel2d' || model === 'peel3d' || (model === 'cone' && !top)) {
            if (!(d <= 4)) far.push(`${model} ${dir} ${top ? 'top' : 'bottom'}: ${d.toFixed(1)} px`);
          }
          if (model === 'peel3d' && dir > 0 && top) await page.screenshot({ path: path.join(artifacts, 'viewer-corner-under-pointer.png') });
          await page.mouse.move(a.x, a.y, { steps: 4 });
          await page.mouse.up();
          await waitTurnEnd();
          await page.evaluate(() => document.querySelector('page-turn-book').goTo(3));
        }
      }
    }
    assert.deepEqual(far, []);
  });

  test('peel3d dragged above the book\'s head or below its foot lifts its flap off the page, never flat in its plane', async () => {
    await openDemo();
    await page.evaluate(() => document.querySelector('page-turn-book').goTo(3));
    await page.evaluate(() => document.querySelector('page-turn-book').setAttribute('model', 'peel3d'));
    await page.waitForFunction(() => document.querySelector('page-turn-book').serverModel === 'peel3d', null, { timeout: 10000 });
    const lows = [];
    for (const [name, from, to] of [['above the head', [W, H], [0.4 * W, 1.35 * H]], ['below the foot', [W, 0], [0.4 * W, -0.3 * H]],
      ['far above', [W, H], [0.1 * W, 2 * H]]]) {
      const a = await corner(from[0], from[1]);
      const b = await corner(to[0], to[1]);
      await page.mouse.move(a.x, a.y);
      await page.mouse.down();
      for (let k = 1; k <= 12; ++k) {
        await page.mouse.move(a.x + ((b.x - a.x) * k) / 12, a.y + ((b.y - a.y) * k) / 12);
        await sleep(16);
      }
      await page.waitForFunction(() => { const e = document.querySelector('page-turn-book'); return e.turn?.drawn && e.drawnSeq === e.turn.lastSeq; }, null, { timeout: 5000 });
      await sleep(200);
      // Every vertex that left its place on the page (moved over 1 cm) is off
      // the page's plane: the flap is lifted, not laid on the page.
      const leaf = await page.evaluate(() => {
        const g = document.querySelector('page-turn-book').scene.gridMeshes;
        const b = document.querySelector('page-turn-book');
        const a = g.positions.array;
        let moved = 0;
        let flat = 0;
        let top = 0;
        for (let j = 0; j < g.ny; ++j) {
          for (let i = 0; i < g.nx; ++i) {
            const k = 3 * (j * g.nx + i);
            const x0 = (b.sheet.width * i) / (g.nx - 1);
            const y0 = (b.sheet.height * j) / (g.ny - 1);
            top = Math.max(top, a[k + 2]);
            if (Math.hypot(a[k] - x0, a[k + 1] - y0) > 0.01) {
              ++moved;
              if (a[k + 2] < 0.001) ++flat;
            }
          }
        }
        return { moved, flat, top };
      });
      console.log(`# peel3d ${name}: ${leaf.moved} vertices moved, ${leaf.flat} of them within 1 mm of the page, top ${(1000 * leaf.top).toFixed(1)} mm`);
      await page.screenshot({ path: path.join(artifacts, `viewer-peel3d-${name.replace(/ /g, '-')}.png`) });
      assert.ok(leaf.moved > 0, `${name}: the page turned`);
      if (leaf.flat > 0) lows.push(`${name}: ${leaf.flat} of ${leaf.moved}`);
      await page.mouse.move(a.x, a.y, { steps: 4 });
      await page.mouse.up();
      await waitTurnEnd();
      await page.evaluate(() => document.querySelector('page-turn-book').goTo(3));
    }
    assert.deepEqual(lows, [], 'moved vertices lying in the page plane');
  });

  test('full screen by the button and by f; a dark theme by attribute, its colours custom properties', async () => {
    await openDemo();
    await page.locator('page-turn-book').focus();
    await page.keyboard.press('f');
    await page.waitForFunction(() => {
      const b = document.querySelector('page-turn-book');
      return document.fullscreenElement === b && b.shadowRoot.querySelector('.fullscreen').getAttribute('aria-pressed') === 'true';
    }, null, { timeout: 5000 });
    await sleep(200); // the resize that follows
    const full = await page.evaluate(() => {
      const b = document.querySelector('page-turn-book');
      const r = b.getBoundingClientRect();
      return { w: r.width, h: r.height, vw: innerWidth, vh: innerHeight,
        pressed: b.shadowRoot.querySelector('.fullscreen').getAttribute('aria-pressed') };
    });
    assert.equal(full.pressed, 'true');
    assert.ok(Math.abs(full.w - full.vw) < 2 && Math.abs(full.h - full.vh) < 2, JSON.stringify(full));
    await sleep(300);
    await page.screenshot({ path: path.join(artifacts, 'viewer-fullscreen.png') });
    await page.locator('page-turn-book').locator('button.fullscreen').click();
    await page.waitForFunction(() => !document.fullscreenElement, null, { timeout: 5000 });
    // Dark, by attribute: the toolbar's and the scene's colours change.
    const colours = () => page.evaluate(() => {
      const b = document.querySelector('page-turn-book');
      const bar = getComputedStyle(b.shadowRoot.querySelector('.bar'));
      const c = new Uint8Array(4);
      const gl = b.shadowRoot.querySelector('canvas').getContext('webgl2') ?? b.shadowRoot.querySelector('canvas').getContext('webgl');
      b.scene.render();
      gl.readPixels(2, 2, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, c);
      return { bar: bar.backgroundColor, text: bar.color, corner: [...c.slice(0, 3)] };
    });
    const light = await colours();
    await page.evaluate(() => document.querySelector('page-turn-book').setAttribute('theme', 'dark'));
    await sleep(200);
    const dark = await colours();
    console.log(`# theme: light ${JSON.stringify(light)}, dark ${JSON.stringify(dark)}`);
    assert.notEqual(dark.bar, light.bar);
    assert.ok(dark.corner.every((v) => v < 60), `the scene's background is dark: ${dark.corner}`);
    assert.ok(light.corner.every((v) => v > 200), `and was light: ${light.corner}`);
    await page.screenshot({ path: path.join(artifacts, 'viewer-dark.png') });
    // An embedder's own colour.
    await page.evaluate(() => document.querySelector('page-turn-book').style.setProperty('--ptb-bar', 'rgb(10, 80, 20)'));
    assert.equal((await colours()).bar, 'rgb(10, 80, 20)');
    await page.evaluate(() => { const b = document.querySelector('page-turn-book'); b.removeAttribute('theme'); b.style.removeProperty('--ptb-bar'); });
  });

  test('axe-core finds no accessibility violation, light and dark, before and after a turn', async () => {
    await openDemo();
    // The pages drawn in the canvas are named for screen readers, with the manifest's summary.
    const names = () => page.evaluate(() => [...document.querySelector('page-turn-book').shadowRoot
      .querySelectorAll('.shown-pages [role="img"]')].map((e) => e.getAttribute('aria-label')));
    assert.deepEqual(await names(), ['Page 1: Title page, with a figure']);
    await page.evaluate(() => document.querySelector('page-turn-book').goTo(1));
    assert.deepEqual(await names(), ['Page 2: Chapter 1 begins', 'Page 3: Figure 3']);
    await page.evaluate(() => document.querySelector('page-turn-book').goTo(0));
    await page.addScriptTag({ path: path.join(repo, 'web/node_modules/axe-core/axe.min.js') });
    const violations = () => page.evaluate(async () => (await axe.run(document)).violations
      .map((v) => `${v.id} (${v.impact}): ${v.nodes.map((n) => n.target.join(' ')).join(', ')}`));
    assert.deepEqual(await violations(), []);
    await page.evaluate(() => document.querySelector('page-turn-book').setAttribute('theme', 'dark'));
    assert.deepEqual(await violations(), [], 'dark');
    await page.evaluate(() => document.querySelector('page-turn-book').removeAttribute('theme'));
    await page.evaluate(() => document.querySelector('page-turn-book').next());
    await waitTurnEnd();
    assert.deepEqual(await violations(), [], 'after a turn');
  });

  test('ctrl + wheel zooms about the pointer and a drag then pans, never turns; keys zoom and 0 resets', async () => {
    await openDemo();
    const view = () => page.evaluate(() => {
      const b = document.querySelector('page-turn-book');
      return { k: b.zoom, at: b.zoomAt, px: b.scene.pagePixels().width, turning: !!b.turn, spread: b.spread };
    });
    const before = await view();
    const target = await corner(0.5 * W, 0.7 * H); // a line of the title page
    await page.mouse.move(target.x, target.y);
    await page.keyboard.down('Control');
    for (let k = 0; k < 4; ++k) await page.mouse.wheel(0, -60);
    await page.keyboard.up('Control');
    await sleep(200);
    const zoomed = await view();
    assert.ok(zoomed.k > 2, `zoom ${zoomed.k}`);
    assert.ok(zoomed.px > 2 * before.px, `the page drawn ${zoomed.px} px wide, ${before.px} before`);
    // The book point under the pointer stayed under it.
    const under = await page.evaluate(([x, y]) => document.querySelector('page-turn-book').scene.pick(x, y), [target.x, target.y]);
    assert.ok(Math.hypot(under.x - 0.5 * W, under.y - 0.7 * H) < 0.01 * W, JSON.stringify(under));
    await page.screenshot({ path: path.join(artifacts, 'viewer-zoomed.png') });
    // A drag pans (from the outer half of the page, where it would turn it unzoomed).
    const c = target;
    await page.mouse.move(c.x, c.y);
    await page.mouse.down();
    await page.mouse.move(c.x - 200, c.y + 40, { steps: 8 });
    await page.mouse.up();
    const panned = await view();
    assert.equal(panned.turning, false, 'no turn while zoomed');
    assert.ok(panned.at.x > zoomed.at.x + 0.005, `panned: ${JSON.stringify(zoomed.at)} → ${JSON.stringify(panned.at)}`);
    await page.locator('page-turn-book').focus();
    await page.keyboard.press('0');
    assert.equal((await view()).k, 1);
    await page.keyboard.press('+');
    assert.equal((await view()).k, 1.5);
    // A turn shows the whole page again.
    await page.keyboard.press('ArrowRight');
    await waitTurnEnd();
    const after = await view();
    assert.equal(after.k, 1);
    assert.equal(after.spread, 1);
  });

  test('a double click inside a page zooms into it and another zooms back out; clicks at the edge still turn at once', async () => {
    await openDemo();
    const view = () => page.evaluate(() => { const b = document.querySelector('page-turn-book'); return { k: b.zoom, spread: b.spread, turning: !!b.turn }; });
    const inside = await corner(0.6 * W, 0.5 * H); // the outer half, short of the edge's click zone
    await page.mouse.dblclick(inside.x, inside.y);
    await sleep(100);
    const zoomed = await view();
    assert.equal(zoomed.k, 2.5, 'double click zooms in');
    assert.equal(zoomed.spread, 0, 'and turns nothing');
    const under = await page.evaluate(([x, y]) => document.querySelector('page-turn-book').scene.pick(x, y), [inside.x, inside.y]);
    assert.ok(Math.hypot(under.x - 0.6 * W, under.y - 0.5 * H) < 0.01 * W, `the point clicked stays under the pointer: ${JSON.stringify(under)}`);
    await page.screenshot({ path: path.join(artifacts, 'viewer-double-click-zoom.png') });
    await page.mouse.dblclick(inside.x, inside.y);
    await sleep(100);
    assert.equal((await view()).k, 1, 'a second double click zooms back out');
    // A single click at the edge turns without waiting for a second one.
    const edge = await corner(0.95 * W, 0.5 * H);
    await page.mouse.click(edge.x, edge.y);
    await sleep(50);
    assert.equal((await view()).turning, true, 'the edge click turned at once');
    await waitTurnEnd();
  });

  test('the page overview: every page a thumbnail, loaded as it scrolls into view; a pick goes there, Escape closes', async () => {
    // A 500-page book: the demo's canvases over and over (served by the test).
    const demo = JSON.parse(readFileSync(path.join(repo, 'web/demo/manifest.json'), 'utf8'));
    const canvases = demo.items.filter((c) => c.items);
    const items = Array.from({ length: 500 }, (_, k) => {
      const c = structuredClone(canvases[k % canvases.length]);
      c.id = `${c.id}-copy${k}`;
      c.label = { en: [String(k + 1)] };
      return c;
    });
    const big = { ...demo, id: `http://127.0.0.1:${port}/demo/big.json`, items, structures: undefined, label: { en: ['Five hundred pages'] } };
    await page.route('**/demo/big.json', (route) => route.fulfill({ contentType: 'application/json', body: JSON.stringify(big) }));
    await openDemo();
    await page.evaluate(() => document.querySelector('page-turn-book').setAttribute('manifest', 'demo/big.json'));
    await page.waitForFunction(() => document.querySelector('page-turn-book').book?.title === 'Five hundred pages', null, { timeout: 15000 })
      .catch(async (e) => { throw new Error(`${e.message}: ${await page.evaluate(() => document.querySelector('page-turn-book').shadowRoot.querySelector('.message').textContent)}`); });
    // (The demo's non-paged canvases, a fold-out's flap, are not pages.)
    const count = await page.evaluate(() => document.querySelector('page-turn-book').book.pages.length);
    assert.ok(count > 450, `${count} pages`);
    const panel = () => page.evaluate(() => {
      const b = document.querySelector('page-turn-book');
      const r = b.shadowRoot;
      const o = r.querySelector('.overview');
      return { open: !o.hidden, buttons: o.querySelectorAll('button[data-page]').length,
        requested: o.querySelectorAll('img[src]').length, current: [...o.querySelectorAll('[aria-current="page"]')].map((e) => e.dataset.page),
        focused: r.activeElement?.dataset?.page ?? null, expanded: r.querySelector('.overview-button').getAttribute('aria-expanded'),
        pages: b.pages };
    });
    await page.evaluate(() => document.querySelector('page-turn-book').goTo(250));
    await page.evaluate(() => document.querySelector('page-turn-book').shadowRoot.querySelector('.overview-button').click());
    await sleep(300);
    let o = await panel();
    assert.equal(o.open, true);
    assert.equal(o.expanded, 'true');
    assert.equal(o.buttons, count);
    assert.ok(o.current.includes('250'), `the pages shown are marked: ${o.current}`);
    assert.ok(o.focused !== null && o.current.includes(o.focused), `the focus is on the current page: ${o.focused}`);
    assert.ok(o.requested > 0 && o.requested < 100, `${o.requested} of ${count} thumbnails requested`);
    console.log(`# overview of ${count} pages: ${o.requested} thumbnails requested on opening`);
    await page.screenshot({ path: path.join(artifacts, 'viewer-overview.png') });
    await page.addScriptTag({ path: path.join(repo, 'web/node_modules/axe-core/axe.min.js') });
    const violations = await page.evaluate(async () => (await axe.run(document)).violations
      .map((v) => `${v.id}: ${v.nodes.slice(0, 2).map((n) => n.failureSummary).join(' | ')}`));
    assert.deepEqual(violations, [], 'axe-core with the overview open');
    // Scrolling the panel requests the thumbnails that come into view.
    await page.evaluate(() => { document.querySelector('page-turn-book').shadowRoot.querySelector('.overview').scrollTop = 0; });
    await sleep(300);
    const scrolled = (await panel()).requested;
    assert.ok(scrolled > o.requested, `scrolled to the top: ${scrolled} requested`);
    // A pick: page 3 (index 2).
    await page.evaluate(() => document.querySelector('page-turn-book').shadowRoot.querySelector('.overview button[data-page="2"]').click());
    await sleep(200);
    o = await panel();
    assert.equal(o.open, false);
    assert.equal(o.expanded, 'false');
    assert.ok(o.pages.includes(2), `went to page 3: ${o.pages}`);
    // Escape closes it, and no key turns a page under it.
    await page.evaluate(() => document.querySelector('page-turn-book').openOverview());
    await page.keyboard.press('ArrowRight');
    assert.ok((await panel()).pages.includes(2), 'an arrow key does not turn under the overview');
    await page.keyboard.press('Escape');
    assert.equal((await panel()).open, false);
    await page.unroute('**/demo/big.json');
  });

  test('a page alone within the book faces blank paper; only the covers\' insides are endpaper', async () => {
    await openDemo();
    const sides = () => page.evaluate(() => {
      const b = document.querySelector('page-turn-book');
      const name = (m) => (m.material.map === b.scene.blank ? 'blank' : m.material.map === b.scene.endpaper ? 'endpaper' : 'page');
      return { left: name(b.scene.left), right: name(b.scene.right), pages: b.pages };
    });
    assert.deepEqual((await sides()).left, 'endpaper', 'inside the front cover');
    const alone = await page.evaluate(() => document.querySelector('page-turn-book').book.spreads
      .findIndex((sp, k, all) => k > 0 && k < all.length - 1 && (!sp.left || !sp.right)));
    assert.ok(alone > 0, 'the demo has a page alone mid-book (before its fold-out)');
    await page.evaluate((k) => { const b = document.querySelector('page-turn-book'); b.goTo(b.book.spreads[k].pages[0]); }, alone);
    await sleep(200);
    const mid = await sides();
    assert.ok(mid.left === 'blank' || mid.right === 'blank', JSON.stringify(mid));
    assert.ok(mid.left !== 'endpaper' && mid.right !== 'endpaper', JSON.stringify(mid));
    await page.screenshot({ path: path.join(artifacts, 'viewer-blank-before-foldout.png') });
  });

  test('the keyboard turns pages: arrows, Page Up/Down, Home, End', async () => {
    await openDemo();
    await page.locator('page-turn-book').focus();
    await page.keyboard.press('ArrowRight');
    await waitTurnEnd();
    assert.equal((await state()).spread, 1);
    await page.keyboard.press('PageDown');
    await waitTurnEnd();
    assert.equal((await state()).spread, 2);
    await page.keyboard.press('ArrowLeft');
    await waitTurnEnd();
    assert.equal((await state()).spread, 1);
    await page.keyboard.press('PageUp');
    await waitTurnEnd();
    assert.equal((await state()).spread, 0);
    await page.keyboard.press('End');
    const s = await state();
    assert.equal(s.spread, s.spreads - 1);
    await page.keyboard.press('Home');
    assert.equal((await state()).spread, 0);
    // A click near the outer edge of the right page turns it; on the left page, back.
    const edge = await corner(W * 0.95, H * 0.5);
    await page.mouse.click(edge.x, edge.y);
    await waitTurnEnd();
    assert.equal((await state()).spread, 1);
    const leftEdge = await corner(-W * 0.95, H * 0.5);
    await page.mouse.click(leftEdge.x, leftEdge.y);
    await waitTurnEnd();
    assert.equal((await state()).spread, 0);
    // The buttons are focusable and labelled.
    const labels = await page.evaluate(() => [...document.querySelector('page-turn-book').shadowRoot.querySelectorAll('button')].map((b) => b.getAttribute('aria-label')));
    assert.deepEqual(labels, ['Previous page', 'Next page', 'Page overview', 'Full screen']);
  });

  test('a right-to-left manifest is mirrored and turns the other way', async () => {
    await openDemo('demo/manifest-rtl.json');
    const s = await state();
    assert.equal(s.direction, 'right-to-left');
    // The first page (the recto, the outer corner (W, 0) of the book's frame) is on the left of the screen.
    const recto = await corner(W, 0);
    const spine = await corner(0, 0);
    assert.ok(recto.x < spine.x, 'the recto lies left of the spine');
    const still = await screenshot();
    // Drag its corner to the right, across the spine.
    await drag({ x: W - 0.002, y: 0.002 }, { x: 0.05, y: 0.05 }, { release: false });
    await page.waitForFunction(() => document.querySelector('page-turn-book').stats.framesDrawn > 3, null, { timeout: 10000 });
    const p = await corner(0.05, 0.05);
    assert.ok(p.x < spine.x, 'mid-drag the pointer is still left of the spine');
    const duringPng = await png();
    writeFileSync(path.join(artifacts, 'viewer-midturn-rtl.png'), duringPng);
    const during = readPng(duringPng);
    assert.ok(changedFraction(still, during) > 0.03);
    await page.mouse.up();
    await waitTurnEnd();
    assert.equal((await state()).spread, 0, 'not past the spine: falls back');
    await drag({ x: W - 0.002, y: 0.002 }, { x: -0.09, y: 0.03 });
    await waitTurnEnd();
    assert.equal((await state()).spread, 1, 'dragged rightwards past the spine: turned');
    const end = await corner(-0.09, 0.03);
    assert.ok(end.x > spine.x, 'the drag went to the right of the screen');
    // ArrowLeft goes forward in a right-to-left book.
    await page.locator('page-turn-book').focus();
    await page.keyboard.press('ArrowLeft');
    await waitTurnEnd();
    assert.equal((await state()).spread, 2);
    await page.keyboard.press('ArrowRight');
    await waitTurnEnd();
    assert.equal((await state()).spread, 1);
  });

  test('mid-turn screenshots of every model the server offers', async () => {
    await openDemo();
    const models = await page.evaluate(() => [...document.querySelector('page-turn-book').shadowRoot.querySelectorAll('option')].map((o) => o.value));
    assert.ok(models.includes('peel2d') && models.includes('cone'), `models offered: ${models}`);
    let shots = 0;
    for (const model of models) {
      await page.evaluate((m) => document.querySelector('page-turn-book').setAttribute('model', m), model);
      const ok = await page.waitForFunction((m) => {
        const st = document.querySelector('page-turn-book').shadowRoot.querySelector('.status').textContent;
        return st.startsWith(`Live: ${m} `) || st.startsWith('Server:');
      }, model, { timeout: 10000 }).then(() => true, () => false);
      const status = (await state()).status;
      if (!ok || !status.startsWith(`Live: ${model} `)) {
        console.log(`# ${model}: not served live here (${status}); no screenshot`);
        continue;
      }
      const drawn0 = (await state()).stats.framesDrawn;
      await drag({ x: W - 0.002, y: 0.002 }, { x: 0.03, y: 0.07 }, { release: false });
      await page.waitForFunction((n) => document.querySelector('page-turn-book').stats.framesDrawn > n + 3, drawn0, { timeout: 10000 });
      await sleep(150);
      writeFileSync(path.join(artifacts, `viewer-midturn-${model}.png`), await png());
      ++shots;
      await page.mouse.up();
      await waitTurnEnd();
    }
    console.log(`# wrote ${shots} mid-turn screenshots to ${artifacts}`);
    assert.ok(shots >= 2);
    assert.deepEqual(errors, []);
  });

  test('two books on one page keep their own state; goTo and the events', async () => {
    await page.goto(`http://127.0.0.1:${port}/two-books.html`);
    await page.waitForFunction(() => [...document.querySelectorAll('page-turn-book')].every((b) => b.book && b.connectionState === 'ready'), null, { timeout: 20000 });
    const read = () => page.evaluate(() => [...document.querySelectorAll('page-turn-book')].map((b) => ({
      spread: b.spread, direction: b.book.direction, model: b.shadowRoot.querySelector('select.model').value, turns: b.stats.turns })));
    let books = await read();
    assert.deepEqual(books.map((b) => [b.direction, b.model]), [['left-to-right', 'peel2d'], ['right-to-left', 'cylinder']]);
    const events = page.evaluate(() => new Promise((resolve) => {
      const seen = [];
      const b = document.getElementById('ltr');
      for (const type of ['turnstart', 'turnend', 'pagechange']) {
        b.addEventListener(type, (ev) => {
          seen.push([type, ev.detail.direction ?? ev.detail.spread]);
          if (type === 'turnend') resolve(seen);
        });
      }
    }));
    await page.evaluate(() => document.getElementById('ltr').next());
    assert.deepEqual(await events, [['turnstart', 'forward'], ['pagechange', 1], ['turnend', 'forward']]);
    books = await read();
    assert.equal(books[0].spread, 1);
    assert.equal(books[1].spread, 0, 'the other book did not move');
    assert.equal(books[1].turns, 0);
    await page.evaluate(() => document.getElementById('rtl').goTo(9));
    books = await read();
    assert.equal(books[1].spread, 5, 'goTo(9): the spread holding page index 9 (pages 10-11)');
    assert.equal(books[0].spread, 1);
  });

  test('touch and pen pointers drag pages; only the corners are the book\'s, the rest scrolls (a pinch is the book\'s zoom)', async () => {
    await openDemo();
    const touchAction = await page.evaluate(() => {
      const r = document.querySelector('page-turn-book').shadowRoot;
      return { canvas: getComputedStyle(r.querySelector('canvas')).touchAction,
        corners: [...r.querySelectorAll('.corner')].filter((z) => !z.hidden).map((z) => getComputedStyle(z).touchAction) };
    });
    assert.equal(touchAction.canvas, 'pan-y');
    assert.deepEqual(touchAction.corners, ['none', 'none'], 'the right page\'s two corners (page 1 has no left page)');
    for (const [pointerType, want] of [['touch', 1], ['pen', 2]]) {
      const a = await corner(W - 0.002, 0.002);
      const b = await corner(-0.1, 0.02);
      // Pointer events as a touch screen or a pen sends them.
      await page.evaluate(([a, b, pointerType]) => {
        const canvas = document.querySelector('page-turn-book').shadowRoot.querySelector('canvas');
        const fire = (type, p) => canvas.dispatchEvent(new PointerEvent(type, { pointerType, pointerId: 7, isPrimary: true,
          clientX: p.x, clientY: p.y, bubbles: true, cancelable: true, composed: true, button: 0, buttons: type === 'pointerup' ? 0 : 1 }));
        fire('pointerdown', a);
        for (let k = 1; k <= 12; ++k) fire('pointermove', { x: a.x + ((b.x - a.x) * k) / 12, y: a.y + ((b.y - a.y) * k) / 12 });
        fire('pointerup', b);
      }, [a, b, pointerType]);
      await waitTurnEnd();
      assert.equal((await state()).spread, want, `${pointerType} drag turned the page`);
    }
  });

  test('the grid follows the page\'s size on screen; a bad manifest is reported', async () => {
    await openDemo();
    const gridOf = async () => page.evaluate(() => document.querySelector('page-turn-book').connection.ready.grid);
    const [nx0] = await gridOf();
    await page.setViewportSize({ width: 640, height: 360 });
    await page.waitForFunction((n) => document.querySelector('page-turn-book').connection.ready.grid[0] < 0.75 * n, nx0, { timeout: 10000 });
    const [nx1, ny1] = await gridOf();
    console.log(`# grid ${nx0} columns at 900 × 640 px, ${nx1}x${ny1} at 640 × 360 px`);
    assert.ok(ny1 > nx1, 'rows in the page\'s proportion');
    await page.setViewportSize({ width: 900, height: 640 });
    await page.evaluate(() => document.querySelector('page-turn-book').setAttribute('manifest', 'demo/no-such-manifest.json'));
    await page.waitForFunction(() => document.querySelector('page-turn-book').shadowRoot.querySelector('.message').textContent.includes('404'), null, { timeout: 10000 });
    const message = await page.evaluate(() => document.querySelector('page-turn-book').shadowRoot.querySelector('.message').textContent);
    assert.match(message, /could not load the manifest demo\/no-such-manifest.json: HTTP 404/);
  });

  test('off screen or in a hidden tab the book asks for the smallest grid and draws nothing; back, the grid that fits', async () => {
    await openDemo();
    const state = () => page.evaluate(() => {
      const b = document.querySelector('page-turn-book');
      return { served: b.connection.ready.grid, renders: b.stats.renders, parked: b.dataset.parked };
    });
    const [nx0, ny0] = (await state()).served;
    assert.ok(nx0 > 4, `the fitted grid ${nx0}x${ny0}`);
    const servedIs = (g) => page.waitForFunction((g) => {
      const r = document.querySelector('page-turn-book').connection.ready;
      return r && r.grid[0] === g[0] && r.grid[1] === g[1];
    }, g, { timeout: 10000 });
    // Scrolled out of view.
    await page.evaluate(() => {
      const spacer = document.createElement('div');
      spacer.id = 'spacer';
      spacer.style.height = '3000px';
      document.body.append(spacer);
      scrollTo(0, 2500);
    });
    await servedIs([4, 4]);
    const off = await state();
    assert.equal(off.parked, 'true');
    await page.evaluate(() => document.querySelector('page-turn-book').next());
    await sleep(1200);
    assert.equal((await state()).renders, off.renders, 'nothing drawn off screen');
    await page.evaluate(() => scrollTo(0, 0));
    await servedIs([nx0, ny0]);
    assert.equal((await state()).parked, 'false');
    await sleep(200);
    assert.ok((await state()).renders > off.renders, 'drawn again on screen');
    // A hidden tab (the Page Visibility API, as a browser reports a background tab).
    await page.evaluate(() => {
      Object.defineProperty(document, 'hidden', { value: true, configurable: true });
      document.dispatchEvent(new Event('visibilitychange'));
    });
    await servedIs([4, 4]);
    await page.evaluate(() => {
      Object.defineProperty(document, 'hidden', { value: false, configurable: true });
      document.dispatchEvent(new Event('visibilitychange'));
    });
    await servedIs([nx0, ny0]);
    await page.evaluate(() => document.getElementById('spacer').remove());
    // Zoomed in, no page turns: the small grid too; a turn zooms out and asks for the fitted one.
    await page.evaluate(() => document.querySelector('page-turn-book').setZoom(3));
    await servedIs([4, 4]);
    assert.equal((await state()).parked, 'false', 'zoomed in, the book is still drawn');
    await page.evaluate(() => document.querySelector('page-turn-book').next());
    await servedIs([nx0, ny0]);
    await waitTurnEnd();
  });

  test('with the server stopped the viewer says so, still turns pages, and reconnects', async () => {
    await openDemo();
    await stopServer(server);
    await page.waitForFunction(() => document.querySelector('page-turn-book').connectionState === 'offline', null, { timeout: 10000 });
    let s = await state();
    assert.match(s.status, /built-in peel2d/);
    const still = await screenshot();
    await drag({ x: W - 0.002, y: 0.002 }, { x: 0.02, y: 0.05 }, { release: false });
    const during = await screenshot();
    assert.ok(changedFraction(still, during) > 0.03, 'the page curls locally');
    await page.mouse.up();
    await waitTurnEnd();
    await page.locator('page-turn-book').focus();
    await page.keyboard.press('ArrowRight');
    await waitTurnEnd();
    s = await state();
    assert.equal(s.spread, 1, 'turned without the server');
    assert.ok(s.stats.localPoses > 10, `poses computed in the browser: ${s.stats.localPoses}`);
    // Back up on the same port: the viewer reconnects by itself (backoff ≤ 15 s).
    server = await startServer(port);
    await page.waitForFunction(() => document.querySelector('page-turn-book').connectionState === 'ready', null, { timeout: 45000 });
    assert.match((await state()).status, /^Live:/);
  });
});
