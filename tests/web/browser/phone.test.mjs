// The viewer on a phone, in real headless Chromium with touch (a Pixel 5's
// 393 × 851 CSS px, portrait, and 851 × 393 landscape) against the real server:
// one page at a time with the toolbar on screen, next/prev pan across a spread
// and turn between spreads, a tap on the page's outer part steps, a vertical
// swipe over the page scrolls the document while one from a corner turns it.
// Screenshots go to artifacts/.
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdirSync } from 'node:fs';
import path from 'node:path';
import { repo, skipReason as skip, freePort, sleep, startServer, stopServer, launchChromium } from './harness.mjs';

const artifacts = path.join(repo, 'artifacts');
const W = 0.15;
const H = 0.22;

describe('the viewer on a phone', { skip }, () => {
  let server;
  let port;
  let browser;
  let page;
  const errors = [];

  before(async () => {
    mkdirSync(artifacts, { recursive: true });
    port = await freePort();
    server = await startServer(port);
    browser = await launchChromium({ width: 393, height: 851 }, { hasTouch: true, isMobile: true, deviceScaleFactor: 2 });
    page = await browser.context.newPage();
    page.on('pageerror', (e) => errors.push(e.message));
  });

  after(async () => {
    await browser?.close();
    await stopServer(server);
  });

  const state = () => page.evaluate(() => {
    const b = document.querySelector('page-turn-book');
    const r = b.shadowRoot;
    const bar = r.querySelector('.bar').getBoundingClientRect();
    return { layout: b.dataset.layout, spread: b.spread, focus: b.framed, text: r.querySelector('.pages').textContent,
      barTop: bar.top, barBottom: bar.bottom, barHeight: bar.height, innerHeight, scrollY, turning: !!b.turn };
  });
  const settle = async () => {
    await page.waitForFunction(() => { const b = document.querySelector('page-turn-book'); return !b.turn && !b.viewFrame && !b.tapTimer; }, null, { timeout: 10000 });
    await sleep(100);
  };
  const client = (x, y) => page.evaluate(([x, y]) => document.querySelector('page-turn-book').clientPointOf(x, y), [x, y]);

  /** A touch swipe through Chromium's input pipeline (touch-action and scrolling apply). */
  async function swipe(a, b, steps = 8) {
    const cdp = await browser.context.newCDPSession(page);
    const point = (p) => [{ x: p.x, y: p.y, id: 1 }];
    await cdp.send('Input.dispatchTouchEvent', { type: 'touchStart', touchPoints: point(a) });
    for (let k = 1; k <= steps; ++k) {
      await cdp.send('Input.dispatchTouchEvent', { type: 'touchMove',
        touchPoints: point({ x: a.x + ((b.x - a.x) * k) / steps, y: a.y + ((b.y - a.y) * k) / steps }) });
      await sleep(16);
    }
    await cdp.send('Input.dispatchTouchEvent', { type: 'touchEnd', touchPoints: [] });
    await cdp.detach();
  }

  test('portrait: one page at a time, the toolbar on screen, next and prev through a spread', async () => {
    await page.goto(`http://127.0.0.1:${port}/`);
    await page.waitForFunction(() => document.querySelector('page-turn-book')?.book, null, { timeout: 15000 });
    await page.waitForFunction(() => document.querySelector('page-turn-book').connectionState === 'ready', null, { timeout: 15000 });
    await sleep(500);
    let s = await state();
    assert.equal(s.layout, 'single');
    assert.ok(s.barBottom <= s.innerHeight, `toolbar bottom ${s.barBottom} within the viewport ${s.innerHeight}`);
    assert.ok(s.barHeight <= 80, `a compact toolbar: ${s.barHeight} px, two rows at most`);
    assert.equal(s.text, 'Page 1 of 37');
    await page.screenshot({ path: path.join(artifacts, 'phone-portrait-page1.png') });
    const seen = [];
    for (const step of ['next', 'next', 'next', 'prev', 'prev']) {
      await page.evaluate((m) => document.querySelector('page-turn-book')[m](), step);
      await settle();
      s = await state();
      seen.push(`${s.text} [${s.spread} ${s.focus}]`);
    }
    assert.deepEqual(seen, ['Page 2 of 37 [1 left]', 'Page 3 of 37 [1 right]', 'Page 4 of 37 [2 left]',
      'Page 3 of 37 [1 right]', 'Page 2 of 37 [1 left]']);
    await page.screenshot({ path: path.join(artifacts, 'phone-portrait-page2.png') });
    await page.addScriptTag({ path: path.join(repo, 'web/node_modules/axe-core/axe.min.js') });
    const violations = await page.evaluate(async () => (await axe.run(document)).violations.map((v) => v.id));
    assert.deepEqual(violations, [], 'axe-core on the phone layout');
    // Taps: on the right part of the framed page forward, on its left part back.
    const spine = await client(-0.15 * W, 0.5 * H); // the left page framed: the spine is its right edge
    await page.touchscreen.tap(spine.x, spine.y);
    await settle();
    assert.equal((await state()).text, 'Page 3 of 37', 'a tap on the right part of page 2');
    const inner = await client(0.15 * W, 0.5 * H);
    await page.touchscreen.tap(inner.x, inner.y);
    await settle();
    assert.equal((await state()).text, 'Page 2 of 37', 'a tap on the left part of page 3');
    assert.deepEqual(errors, []);
  });

  test('portrait: a vertical swipe over the page scrolls the document, one from the corner turns the page', async () => {
    await page.evaluate(() => {
      const spacer = document.createElement('div');
      spacer.style.height = '1500px';
      document.body.append(spacer);
      scrollTo(0, 0);
    });
    await page.evaluate(() => document.querySelector('page-turn-book').goTo(0));
    await settle();
    const mid = await client(0.5 * W, 0.5 * H);
    await swipe(mid, { x: mid.x, y: mid.y - 300 });
    await sleep(400);
    const s = await state();
    assert.ok(s.scrollY > 100, `the document scrolled: scrollY ${s.scrollY}`);
    assert.equal(s.spread, 0, 'no turn');
    // Let the fling end, then back to the top.
    await page.waitForFunction(() => new Promise((r) => { const y = scrollY; setTimeout(() => r(scrollY === y), 300); }), null, { timeout: 10000 });
    await page.evaluate(() => scrollTo(0, 0));
    await sleep(300);
    assert.equal((await state()).scrollY, 0);
    const a = await client(W - 0.004, 0.004);
    const b = await client(-0.05, 0.06);
    await swipe(a, b, 12);
    await settle();
    const t = await state();
    assert.equal(t.scrollY, 0, 'a corner drag does not scroll');
    assert.equal(t.spread, 1, 'the corner drag turned the page');
  });

  test('portrait: a double tap zooms into the page and another zooms out, without stepping; a single tap still steps', async () => {
    await page.evaluate(() => { scrollTo(0, 0); document.querySelector('page-turn-book').goTo(2); });
    await settle();
    const before = await state();
    const zoom = () => page.evaluate(() => document.querySelector('page-turn-book').zoom);
    const right = await client(0.8 * W, 0.6 * H); // the right part of the framed page: a tap there steps
    await page.touchscreen.tap(right.x, right.y);
    await sleep(80);
    await page.touchscreen.tap(right.x, right.y);
    await settle();
    assert.equal(await zoom(), 2.5, 'double tap zooms in');
    assert.equal((await state()).text, before.text, 'and does not step');
    await page.screenshot({ path: path.join(artifacts, 'phone-double-tap-zoom.png') });
    // 4×: the text of a page, at the texture size the zoomed view asks for.
    await page.evaluate(() => document.querySelector('page-turn-book').setZoom(4));
    await sleep(1500);
    await page.screenshot({ path: path.join(artifacts, 'phone-zoom-4x.png') });
    await page.evaluate(() => document.querySelector('page-turn-book').setZoom(2.5));
    await page.touchscreen.tap(right.x, right.y);
    await sleep(80);
    await page.touchscreen.tap(right.x, right.y);
    await settle();
    assert.equal(await zoom(), 1, 'a second double tap zooms out');
    await page.touchscreen.tap(right.x, right.y);
    await settle();
    assert.notEqual((await state()).text, before.text, 'a single tap steps, once the double tap\'s window has passed');
  });

  test('portrait: a pinch over the page zooms the book itself, sharp, and turns no page', async () => {
    await page.evaluate(() => { scrollTo(0, 0); document.querySelector('page-turn-book').goTo(2); });
    await settle();
    const before = await state();
    const mid = await client(0.5 * W, 0.55 * H);
    const under = await page.evaluate(([x, y]) => document.querySelector('page-turn-book').scene.pick(x, y), [mid.x, mid.y]);
    const cdp = await browser.context.newCDPSession(page);
    const fingers = (d) => [{ x: mid.x - d, y: mid.y, id: 1 }, { x: mid.x + d, y: mid.y, id: 2 }];
    await cdp.send('Input.dispatchTouchEvent', { type: 'touchStart', touchPoints: fingers(20) });
    for (let k = 1; k <= 10; ++k) {
      await cdp.send('Input.dispatchTouchEvent', { type: 'touchMove', touchPoints: fingers(20 + 6 * k) });
      await sleep(16);
    }
    await cdp.send('Input.dispatchTouchEvent', { type: 'touchEnd', touchPoints: [] });
    await cdp.detach();
    await sleep(1200);
    const z = await page.evaluate(([x, y]) => {
      const b = document.querySelector('page-turn-book');
      return { k: b.zoom, scale: visualViewport.scale, at: b.scene.pick(x, y) };
    }, [mid.x, mid.y]);
    console.log(`# pinch: the book zoomed ${z.k.toFixed(2)}x, the page's own scale ${z.scale}`);
    assert.ok(z.k > 2.5 && z.k <= 4.5, `the pinch (fingers 40 to 160 px apart) zoomed the book about 4x: ${z.k}`);
    assert.equal(z.scale, 1, 'the document itself is not zoomed');
    assert.ok(Math.hypot(z.at.x - under.x, z.at.y - under.y) < 0.01 * W, `the point between the fingers stays there: ${JSON.stringify(z.at)}`);
    await page.screenshot({ path: path.join(artifacts, 'phone-pinch-zoom.png') });
    const after = await state();
    assert.equal(after.text, before.text, 'no page turned');
    assert.equal(after.turning, false);
    await page.evaluate(() => document.querySelector('page-turn-book').setZoom(1));
  });

  test('portrait: the page overview fits the phone and a tap on a thumbnail goes to its page', async () => {
    await page.evaluate(() => { scrollTo(0, 0); document.querySelector('page-turn-book').goTo(0); });
    await settle();
    const button = await page.evaluate(() => {
      const r = document.querySelector('page-turn-book').shadowRoot.querySelector('.overview-button').getBoundingClientRect();
      return { x: r.x + r.width / 2, y: r.y + r.height / 2 };
    });
    await page.touchscreen.tap(button.x, button.y);
    await sleep(300);
    const o = await page.evaluate(() => {
      const b = document.querySelector('page-turn-book');
      const panel = b.shadowRoot.querySelector('.overview');
      const thumb = panel.querySelector('button[data-page="6"]').getBoundingClientRect();
      return { open: !panel.hidden, width: panel.getBoundingClientRect().width, thumb: { x: thumb.x + thumb.width / 2, y: thumb.y + thumb.height / 2, w: thumb.width } };
    });
    assert.equal(o.open, true);
    assert.ok(o.thumb.w >= 70, `thumbnails ${o.thumb.w} px wide`);
    await page.screenshot({ path: path.join(artifacts, 'phone-overview.png') });
    await page.touchscreen.tap(o.thumb.x, o.thumb.y);
    await settle();
    assert.equal((await state()).text, 'Page 7 of 37');
  });

  test('landscape: the open book fits the viewport\'s height', async () => {
    await page.setViewportSize({ width: 851, height: 393 });
    await page.evaluate(() => scrollTo(0, 0));
    await sleep(600);
    const s = await page.evaluate(() => {
      const b = document.querySelector('page-turn-book');
      const bar = b.shadowRoot.querySelector('.bar').getBoundingClientRect();
      return { layout: b.dataset.layout, height: b.getBoundingClientRect().height, barBottom: bar.bottom, innerHeight };
    });
    assert.equal(s.layout, 'spread');
    assert.ok(s.height <= s.innerHeight, `book ${s.height} px tall in a ${s.innerHeight} px viewport`);
    assert.ok(s.barBottom <= s.innerHeight, `the toolbar (bottom ${s.barBottom}) on screen`);
    await page.screenshot({ path: path.join(artifacts, 'phone-landscape.png') });
  });
});
