// A book whose page size no turn-cache table covers, read with a physical
// model, in real headless Chromium against `pageturn serve` with an empty
// cache directory: the viewer turns pages at once with the server's live
// stand-in and says that the physical model is being prepared, then, once the
// server has computed the table on demand, says it is served from it and turns
// with it. Screenshots to artifacts/.
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdirSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { repo, skipReason as skip, freePort, sleep, startServer, stopServer, launchChromium } from './harness.mjs';

const artifacts = path.join(repo, 'artifacts');

describe('physical models for a page size no table covers', { skip }, () => {
  let server;
  let port;
  let browser;
  let cacheDir;

  before(async () => {
    mkdirSync(artifacts, { recursive: true });
    cacheDir = mkdtempSync(path.join(os.tmpdir(), 'pageturn-on-demand-'));
    port = await freePort();
    server = await startServer(port, ['--cache-dir', cacheDir, '--precompute-workers', '1']);
    browser = await launchChromium({ width: 1000, height: 700 });
  });

  after(async () => {
    await browser?.close();
    await stopServer(server);
    if (cacheDir) rmSync(cacheDir, { recursive: true, force: true });
  });

  test('the stand-in turns at once, the status says so, then the table serves', async () => {
    // The demo book with wider pages (1650 × 2200: a page 0.165 m wide).
    const demo = JSON.parse(readFileSync(path.join(repo, 'web/demo/manifest.json'), 'utf8'));
    for (const c of demo.items) if (c.width === 1500) c.width = 1650;
    const page = await browser.context.newPage();
    await page.route('**/demo/wide.json', (route) => route.fulfill({ contentType: 'application/json', body: JSON.stringify(demo) }));
    await page.goto(`http://127.0.0.1:${port}/`);
    await page.waitForFunction(() => document.querySelector('page-turn-book')?.connectionState === 'ready', null, { timeout: 15000 });
    await page.evaluate(() => {
      const b = document.querySelector('page-turn-book');
      b.setAttribute('manifest', 'demo/wide.json');
      b.setAttribute('model', 'spring-dihedral');
    });
    const status = () => page.evaluate(() => document.querySelector('page-turn-book').shadowRoot.querySelector('.status').textContent);
    await page.waitForFunction(() => document.querySelector('page-turn-book').connection.ready?.stand_in === 'peel3d', null, { timeout: 15000 });
    const t0 = Date.now();
    assert.match(await status(), /^Preparing spring-dihedral: \d+%$/);
    assert.match(await page.evaluate(() => document.querySelector('page-turn-book').shadowRoot.querySelector('.status').title), /until then it turns with peel3d/);
    assert.equal(await page.evaluate(() => document.querySelector('page-turn-book').sheet.width), 0.165);
    // A turn at once, from the stand-in.
    await page.evaluate(() => document.querySelector('page-turn-book').next());
    await page.waitForFunction(() => !document.querySelector('page-turn-book').turn, null, { timeout: 15000 });
    const during = await page.evaluate(() => document.querySelector('page-turn-book').stats.framesDrawn);
    assert.ok(during > 0, 'frames from the stand-in');
    await page.screenshot({ path: path.join(artifacts, 'on-demand-preparing.png') });
    // Then the table.
    await page.waitForFunction(() => document.querySelector('page-turn-book').connection.ready?.source === 'cache', null, { timeout: 240000 });
    console.log(`# the table for a 0.165 m page after ${((Date.now() - t0) / 1000).toFixed(1)} s of the stand-in`);
    assert.match(await status(), /^Live: spring-dihedral \(cache\)/);
    await page.evaluate(() => document.querySelector('page-turn-book').next());
    await page.waitForFunction(() => !document.querySelector('page-turn-book').turn, null, { timeout: 15000 });
    const after = await page.evaluate(() => document.querySelector('page-turn-book').stats.framesDrawn);
    assert.ok(after > during, 'frames from the table');
    await page.screenshot({ path: path.join(artifacts, 'on-demand-served.png') });
  });

  test('the page size comes from page-size, else the manifest\'s Physical Dimensions, and is what the server is asked for', async () => {
    const demo = JSON.parse(readFileSync(path.join(repo, 'web/demo/manifest.json'), 'utf8'));
    // 1500 × 2200 canvas units at 0.1 mm each: a 150 × 220 mm page... at 0.12 mm, 180 × 264 mm.
    demo.service = [{ id: 'https://example.org/physdim', type: 'Service', profile: 'http://iiif.io/api/annex/services/physdim',
      physicalScale: 0.12, physicalUnits: 'mm' }];
    const page = await browser.context.newPage();
    await page.route('**/demo/physdim.json', (route) => route.fulfill({ contentType: 'application/json', body: JSON.stringify(demo) }));
    await page.goto(`http://127.0.0.1:${port}/`);
    await page.waitForFunction(() => document.querySelector('page-turn-book')?.connectionState === 'ready', null, { timeout: 15000 });
    const asked = () => page.evaluate(() => {
      const b = document.querySelector('page-turn-book');
      return { sheet: b.sheet, source: b.pageSizeSource, served: b.connection.ready?.page };
    });
    assert.equal((await asked()).source, 'default');
    await page.evaluate(() => document.querySelector('page-turn-book').setAttribute('manifest', 'demo/physdim.json'));
    await page.waitForFunction(() => document.querySelector('page-turn-book').connection.ready?.page?.width === 0.18, null, { timeout: 15000 });
    let a = await asked();
    assert.equal(a.source, 'manifest');
    assert.deepEqual(a.sheet, { width: 0.18, height: 0.264 });
    assert.deepEqual(a.served, { width: 0.18, height: 0.264 });
    // The attribute wins over the manifest.
    await page.evaluate(() => document.querySelector('page-turn-book').setAttribute('page-size', '6x9in'));
    await page.waitForFunction(() => document.querySelector('page-turn-book').connection.ready?.page?.width === 0.1524, null, { timeout: 15000 });
    a = await asked();
    assert.equal(a.source, 'attribute');
    assert.deepEqual(a.served, { width: 0.1524, height: 0.2286 });
    // The paper, asked for as it changes.
    await page.evaluate(() => document.querySelector('page-turn-book').setAttribute('paper', 'card250'));
    await page.waitForFunction(() => document.querySelector('page-turn-book').connection.ready?.paper === 'card250', null, { timeout: 15000 });
    // A bad value is said, and the manifest's size stands.
    await page.evaluate(() => document.querySelector('page-turn-book').setAttribute('page-size', 'A5'));
    await page.waitForFunction(() => document.querySelector('page-turn-book').shadowRoot.querySelector('.message').textContent.includes('page-size'), null, { timeout: 10000 });
    a = await asked();
    assert.equal(a.source, 'manifest');
    await page.close();
  });
});
