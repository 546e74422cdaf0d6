// The viewer embedded in a page of another origin, in real headless Chromium:
// web/embed.html served by a second HTTP server (another port: another
// origin) loads the one-file bundle (scripts/bundle) from `pageturn serve`,
// reads the demo's manifest and pages there, and connects its WebSocket. With
// --allow-origin naming some other site the same page is refused: no CORS
// header, so the module does not load. Screenshot to artifacts/.
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { createServer } from 'node:http';
import { existsSync, mkdirSync, readFileSync } from 'node:fs';
import path from 'node:path';
import { repo, skipReason, freePort, sleep, startServer, stopServer, launchChromium } from './harness.mjs';

const artifacts = path.join(repo, 'artifacts');
const bundle = path.join(repo, 'web/dist/page-turn-book.js');  // lint-refs: allow (built by scripts/bundle)
const skip = skipReason || (!existsSync(bundle) && 'web/dist/page-turn-book.js is missing (scripts/bundle)');  // lint-refs: allow

/** A plain HTTP server for web/embed.html alone: the embedding site. */
function embeddingSite(port) {
  const page = readFileSync(path.join(repo, 'web/embed.html'));
  const server = createServer((req, res) => {
    if (req.url.startsWith('/embed.html')) {
      res.writeHead(200, { 'content-type': 'text/html; charset=utf-8' });
      res.end(page);
    } else {
      res.writeHead(404);
      res.end();
    }
  });
  return new Promise((resolve) => server.listen(port, '127.0.0.1', () => resolve(server)));
}

describe('the viewer embedded from another origin', { skip }, () => {
  let site;
  let sitePort;
  let browser;

  before(async () => {
    mkdirSync(artifacts, { recursive: true });
    sitePort = await freePort();
    site = await embeddingSite(sitePort);
    browser = await launchChromium({ width: 1000, height: 760 });
  });

  after(async () => {
    await browser?.close();
    site?.close();
  });

  test('loads the bundle, the book and its pages cross-origin, and connects', async () => {
    const port = await freePort();
    const server = await startServer(port);
    try {
      const page = await browser.context.newPage();
      const errors = [];
      page.on('pageerror', (e) => errors.push(e.message));
      const responses = [];
      page.on('response', (r) => responses.push({ url: r.url(), status: r.status(), acao: r.headers()['access-control-allow-origin'] }));
      await page.goto(`http://127.0.0.1:${sitePort}/embed.html?server=http://127.0.0.1:${port}`);
      await page.waitForFunction(() => document.querySelector('page-turn-book')?.connectionState === 'ready', null, { timeout: 20000 });
      await page.waitForFunction(() => document.querySelector('page-turn-book').book, null, { timeout: 10000 });
      await sleep(800);
      const s = await page.evaluate(() => ({ origin: location.origin, title: document.querySelector('page-turn-book').book.title,
        text: document.querySelector('page-turn-book').shadowRoot.querySelector('.pages').textContent }));
      assert.notEqual(new URL(`http://127.0.0.1:${port}`).origin, s.origin, 'two origins');
      assert.match(s.text, /^Page 1 of \d+$/);
      const js = responses.find((r) => r.url.endsWith('/dist/page-turn-book.js'));
      assert.equal(js?.status, 200);
      assert.equal(js.acao, `http://127.0.0.1:${sitePort}`);
      // A turn, served live across origins.
      await page.evaluate(() => document.querySelector('page-turn-book').next());
      await page.waitForFunction(() => document.querySelector('page-turn-book').spread === 1, null, { timeout: 10000 });
      const stats = await page.evaluate(() => ({ ...document.querySelector('page-turn-book').stats }));
      assert.ok(stats.framesDrawn > 0, `frames drawn: ${stats.framesDrawn}`);
      await page.screenshot({ path: path.join(artifacts, 'embed-cross-origin.png') });
      assert.deepEqual(errors, []);
      await page.close();
    } finally {
      await stopServer(server);
    }
  });

  test('a server that does not allow the embedding origin refuses it', async () => {
    const port = await freePort();
    const server = await startServer(port, ['--allow-origin', 'https://library.example.org']);
    try {
      const page = await browser.context.newPage();
      await page.goto(`http://127.0.0.1:${sitePort}/embed.html?server=http://127.0.0.1:${port}`);
      await page.waitForSelector('.error', { timeout: 10000 });
      assert.match(await page.textContent('.error'), /could not be loaded/);
      assert.equal(await page.evaluate(() => !!document.querySelector('page-turn-book')), false);
      // The WebSocket, tried directly from this page, is refused too.
      const opened = await page.evaluate((url) => new Promise((r) => {
        const ws = new WebSocket(url);
        ws.onopen = () => r(true);
        ws.onerror = () => r(false);
      }), `ws://127.0.0.1:${port}/ws`);
      assert.equal(opened, false);
      await page.close();
    } finally {
      await stopServer(server);
    }
  });
});
