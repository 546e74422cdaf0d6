#!/usr/bin/env node
// bench/viewer_metrics.mjs: figures of the book viewer (<page-turn-book>,
// web/src/page-turn-book.js) measured in real headless Chromium (Debian's
// /usr/bin/chromium driven by web/node_modules/playwright-core, never a
// downloaded browser) against the real `pageturn serve`, which this script
// starts on a free port (with --cache-dir build/cache when that folder exists)
// and stops at the end. The server and browser helpers are the browser tests'
// (tests/web/browser/harness.mjs).
//
//   node bench/viewer_metrics.mjs [--quick]
//
// Each figure is the median of 3 runs (1 with --quick); the runs are listed too.
// The viewport is 1280 × 800 CSS px. Measured:
//
// 1. First page drawn, ms (performance.now() in the page: 0 is the navigation
//    start). The element dispatches no "drawn" event, so an init script wraps
//    the element's scene.render() (its only draw call) and notes the first
//    render in which every page of the opening spread has its image in its
//    texture (the thumbnail or better: TextureStore entry level >= 1), and the
//    first with the full image (level 2). Also reported: the 'bookload' event
//    (the manifest read and laid out). Each run is a cold
//    load in a fresh browser profile. Done for the demo book
//    (web/demo/manifest.json, through the real demo page web/index.html) and
//    for a synthetic 500-page IIIF Presentation 3 manifest generated here
//    (the demo's 1500 × 2200 canvases, its images p001…p036 cycled), served
//    with page.route together with a copy of the demo page whose element's
//    manifest attribute names it.
// 2. JS heap, MB: after the first page is drawn and 2 s idle, a garbage
//    collection (CDP HeapProfiler.collectGarbage), then CDP
//    Runtime.getHeapUsage's usedSize (the page's V8 heap; textures live on the
//    GPU and canvases' pixels outside it). Same runs as 1.
// 3. A drag of the bottom outer corner across the book with page.mouse (120
//    moves 16 ms apart, the button held), for the default model (cone, the demo
//    page's) and one physical model served from the turn cache when the server
//    has one: the element's stats.framesPerSecond (renders over the last
//    second) and stats.grabsPerSecond (grabs sent over the last second), read
//    at the end of the drag with the button still down; as cross-checks, the
//    WebSocket messages the page sent and received during the drag (playwright
//    websocket framesent / framereceived) divided by the drag's duration, and
//    the share of the drag the page's main thread spent in long tasks (> 50 ms,
//    PerformanceObserver 'longtask'), which is what bounds the frame rate here.
//    Each page.mouse.move returns once Chromium has taken the event, so the
//    drag lasts as long as the page makes it (its duration is printed).
// 4. Bytes transferred for a cold load of the demo, and of web/embed.html
//    (the one-file bundle scripts/bundle makes; fresh profile, no cache,
//    until the first page is drawn + 2 s): the encoded response bodies
//    (playwright request.sizes().responseBodySize) of every HTTP request,
//    all of them and the JavaScript alone, once with Chromium's own
//    Accept-Encoding (the server gzips text) and once with
//    'Accept-Encoding: identity' (context option extraHTTPHeaders). WebSocket
//    traffic is not in these sums.
//
// Prints a Markdown table and, last, one line `JSON: {...}` for a report
// script. Exit status 0 when every figure was measured, else non-zero (1 on an
// error, 2 when the whole run overran its time-out, 130 on a signal); every wait
// has a time-out with a message naming it, and the server and browsers are
// stopped in every case (also on a time-out of the whole run or Ctrl-C).

import { execFileSync } from 'node:child_process';
import { existsSync, readFileSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import {
  repo, binary, skipReason, freePort, sleep, startServer, stopServer, launchChromium,
} from '../tests/web/browser/harness.mjs';

const QUICK = process.argv.includes('--quick');
const RUNS = QUICK ? 1 : 3;
const VIEWPORT = { width: 1280, height: 800 };
const CACHE_DIR = path.join(repo, 'build/cache');
const WAIT_MS = 30000; // any single wait in the page
const WHOLE_RUN_MS = (QUICK ? 6 : 15) * 60 * 1000;
const IDLE_MS = 2000; // idle after the first page, before the heap and the byte sums
const DRAG_STEPS = 120;
const DRAG_STEP_MS = 16;
const SYNTHETIC_PAGES = 500;
const LIVE_MODELS = new Set(['peel2d', 'peel3d', 'cylinder', 'cone']);
const PHYSICAL_PREFERENCE = ['spring-dihedral', 'fem-shell', 'spring-bend', 'spring-basic'];

// Cleanup: every browser and the server, whatever happens --------------------

const browsers = new Set(); // launched and not yet closed
const launches = new Set(); // launches under way (one that timed out may still finish)
let server = null;

async function cleanup() {
  // A launch still under way is waited for (bounded), so that its browser is closed too.
  await Promise.allSettled([...launches].map((p) => withTimeout(p, WAIT_MS, 'a launch to finish before closing it')));
  for (const b of [...browsers]) {
    browsers.delete(b);
    await b.close().catch(() => {});
  }
  const s = server;
  server = null;
  await stopServer(s).catch(() => {});
}

/** A fresh headless Chromium (harness launchChromium: a new profile, so no cache), closed by cleanup() at the latest. */
async function openBrowser(options = {}) {
  const launching = launchChromium(VIEWPORT, options).then((b) => { browsers.add(b); return b; });
  launches.add(launching);
  launching.then(() => launches.delete(launching), () => launches.delete(launching));
  const b = await withTimeout(launching, WAIT_MS, 'launching /usr/bin/chromium');
  return {
    context: b.context,
    async close() { browsers.delete(b); await b.close(); },
  };
}

/** @p promise, or an error naming @p what after @p ms. */
function withTimeout(promise, ms, what) {
  let timer;
  const timeout = new Promise((_, reject) => {
    timer = setTimeout(() => reject(new Error(`timed out after ${ms / 1000} s: ${what}`)), ms);
  });
  return Promise.race([promise, timeout]).finally(() => clearTimeout(timer));
}

/** page.waitForFunction with a time-out whose error says what was waited for. */
async function waitIn(page, what, fn, arg, ms = WAIT_MS) {
  try {
    await page.waitForFunction(fn, arg, { timeout: ms });
  } catch (e) {
    throw new Error(`waiting for ${what} (up to ${ms / 1000} s): ${e.message.split('\n')[0]}`);
  }
}

const median = (xs) => {
  const s = [...xs].sort((a, b) => a - b);
  const n = s.length;
  return n === 0 ? NaN : n % 2 ? s[(n - 1) / 2] : (s[n / 2 - 1] + s[n / 2]) / 2;
};

// In the page: marks on performance.now()'s clock --------------------------

/**
 * Added before every navigation: window.__bench.marks gets 'defined' (the
 * element's class defined), 'bookload', 'connected' (first ready), 'firstRender'
 * (any draw, placeholders included), 'pageDrawn' (the first draw with every
 * page of the spread shown having its thumbnail or full image in its texture),
 * 'pageDrawnFull' (… its full image).
 */
function instrument() {
  const marks = {};
  // Main-thread long tasks (> 50 ms), summed: what bounds the frame rate.
  const longTasks = { count: 0, ms: 0 };
  window.__bench = { marks, longTasks };
  try {
    new PerformanceObserver((list) => {
      for (const e of list.getEntries()) { ++longTasks.count; longTasks.ms += e.duration; }
    }).observe({ type: 'longtask' });
  } catch { /* no Long Tasks API: the sums stay 0 */ }
  const mark = (k) => { if (!(k in marks)) marks[k] = performance.now(); };
  customElements.whenDefined('page-turn-book').then(() => {
    // Upgraded synchronously by customElements.define, before this microtask
    // and before any animation frame: no render is missed.
    const b = document.querySelector('page-turn-book');
    if (!b || !b.scene) return;
    mark('defined');
    b.addEventListener('bookload', () => mark('bookload'));
    b.addEventListener('connection', (ev) => { if (ev.detail.state === 'ready') mark('connected'); });
    const scene = b.scene;
    const render = scene.render;
    scene.render = function benchRender(...args) {
      const result = render.apply(this, args);
      mark('firstRender');
      if (b.book && b.store && b.scene === scene) {
        const shown = b.pages.filter((p) => b.book.pages[p]?.image);
        const levels = shown.map((p) => b.store.entries.get(p)?.level ?? 0);
        if (levels.length && levels.every((l) => l >= 1)) mark('pageDrawn');
        if (levels.length && levels.every((l) => l >= 2)) mark('pageDrawnFull');
      }
      return result;
    };
  });
}

// The synthetic 500-page book ---------------------------------------------

/**
 * web/demo/manifest.json with its single paged canvases repeated to @p n,
 * each with an id of its own and its images' ids made absolute (the manifest
 * is routed at another path than the demo's, where its relative ids would not
 * resolve).
 */
function syntheticManifest(origin, n) {
  const demo = JSON.parse(readFileSync(path.join(repo, 'web/demo/manifest.json'), 'utf8'));
  const pages = demo.items.filter((c) => !c.behavior && c.width === 1500);
  const base = `${origin}/bench/manifest-${n}`;
  const absolute = (id) => new URL(id, `${origin}/demo/manifest.json`).href;
  const items = Array.from({ length: n }, (_, k) => {
    const c = structuredClone(pages[k % pages.length]);
    c.id = `${base}/canvas/${k + 1}`;
    c.label = { none: [String(k + 1)] };
    for (const t of c.thumbnail ?? []) t.id = absolute(t.id);
    for (const page of c.items) for (const a of page.items) {
      a.body.id = absolute(a.body.id);
      a.target = c.id;
    }
    return c;
  });
  return { ...demo, id: `${base}.json`, label: { en: [`A synthetic ${n}-page book`] },
    summary: { en: [`bench/viewer_metrics.mjs: the demo's pages repeated to ${n} canvases.`] },
    items, structures: [] };
}

/**
 * The books measured: how to open each in a page. The demo: the demo page
 * itself. The synthetic one: the demo page's HTML (read from the server) with
 * its element's manifest attribute pointing at the routed manifest, itself
 * routed at the server's root so that its relative imports resolve as the
 * demo page's do.
 */
async function books(origin) {
  const html = await (await fetch(`${origin}/`)).text();
  const demoAttr = 'manifest="demo/manifest.json"';
  if (!html.includes(demoAttr)) throw new Error(`the demo page (web/index.html) has no ${demoAttr}; the synthetic book cannot be pointed at`);
  const manifestPath = `/bench/manifest-${SYNTHETIC_PAGES}.json`;
  const synthetic = JSON.stringify(syntheticManifest(origin, SYNTHETIC_PAGES));
  const syntheticHtml = html.replace(demoAttr, `manifest="${manifestPath.slice(1)}"`);
  return [
    { key: 'demo', name: 'demo book', url: `${origin}/`, route: async () => {} },
    {
      key: `synthetic${SYNTHETIC_PAGES}`,
      name: `${SYNTHETIC_PAGES}-page manifest`,
      url: `${origin}/bench-${SYNTHETIC_PAGES}.html`,
      manifestBytes: synthetic.length,
      route: async (page) => {
        await page.route(`${origin}/bench-${SYNTHETIC_PAGES}.html`, (r) => r.fulfill({ contentType: 'text/html; charset=utf-8', body: syntheticHtml }));
        await page.route(`${origin}${manifestPath}`, (r) => r.fulfill({ contentType: 'application/json', body: synthetic }));
      },
    },
  ];
}

// 1 + 2: first page drawn, heap -------------------------------------------

async function measureLoad(book) {
  const browser = await openBrowser();
  try {
    const page = await browser.context.newPage();
    const errors = [];
    page.on('pageerror', (e) => errors.push(e.message));
    await page.addInitScript(instrument);
    await book.route(page);
    await page.goto(book.url, { timeout: WAIT_MS });
    await waitIn(page, `the first page of the ${book.name} drawn`, () => window.__bench?.marks.pageDrawn !== undefined);
    await waitIn(page, `the first page of the ${book.name} drawn at full resolution`, () => window.__bench.marks.pageDrawnFull !== undefined);
    await sleep(IDLE_MS);
    const cdp = await browser.context.newCDPSession(page);
    await withTimeout(cdp.send('HeapProfiler.collectGarbage'), WAIT_MS, 'HeapProfiler.collectGarbage');
    const heap = await withTimeout(cdp.send('Runtime.getHeapUsage'), WAIT_MS, 'Runtime.getHeapUsage');
    await cdp.detach();
    const info = await page.evaluate(() => {
      const b = document.querySelector('page-turn-book');
      return { marks: { ...window.__bench.marks }, pages: b.book.pages.length, spreads: b.spreadCount,
        textures: b.store.entries.size, connection: b.connectionState };
    });
    if (errors.length) console.error(`# warning: page errors loading the ${book.name}: ${errors.join('; ')}`);
    return { ...info, heapUsed: heap.usedSize, heapTotal: heap.totalSize };
  } finally {
    await browser.close();
  }
}

// 3: a drag -----------------------------------------------------------------

/** The model to measure besides cone: a physical one the server serves from its cache, or null. */
function pickPhysical(models) {
  const cached = models.filter((m) => !LIVE_MODELS.has(m));
  return PHYSICAL_PREFERENCE.find((m) => cached.includes(m)) ?? cached[0] ?? null;
}

async function measureDrags(origin, runs) {
  const browser = await openBrowser();
  try {
    const page = await browser.context.newPage();
    const errors = [];
    page.on('pageerror', (e) => errors.push(e.message));
    const ws = { sent: 0, received: 0 };
    page.on('websocket', (socket) => {
      socket.on('framesent', () => { ++ws.sent; });
      socket.on('framereceived', () => { ++ws.received; });
    });
    await page.addInitScript(instrument);
    await page.goto(`${origin}/`, { timeout: WAIT_MS });
    await waitIn(page, 'the demo drawn at full resolution', () => window.__bench?.marks.pageDrawnFull !== undefined);
    await waitIn(page, 'the connection to the server ready', () => document.querySelector('page-turn-book').connectionState === 'ready');
    const served = await page.evaluate(() => document.querySelector('page-turn-book').connection.ready.models ?? []);
    const defaultModel = await page.evaluate(() => document.querySelector('page-turn-book').model);
    const physical = pickPhysical(served);
    const models = [defaultModel, ...(physical ? [physical] : [])];
    const results = {};
    for (const model of models) {
      await page.evaluate((m) => document.querySelector('page-turn-book').setAttribute('model', m), model);
      await waitIn(page, `the server serving ${model}`, (m) => {
        const b = document.querySelector('page-turn-book');
        return b.serverModel === m && b.connectionState === 'ready'
          && b.shadowRoot.querySelector('.status').textContent.startsWith(`Live: ${m} `);
      }, model);
      const status = await page.evaluate(() => document.querySelector('page-turn-book').shadowRoot.querySelector('.status').textContent);
      results[model] = { status, runs: [] };
      for (let run = 0; run < runs; ++run) results[model].runs.push(await dragOnce(page, ws, model));
    }
    if (errors.length) console.error(`# warning: page errors during the drags: ${errors.join('; ')}`);
    return { defaultModel, physical, served, results };
  } finally {
    await browser.close();
  }
}

/** One drag of the bottom outer corner of spread 0 across the book, read before the release. */
async function dragOnce(page, ws, model) {
  // From spread 0 at rest.
  await page.evaluate(() => document.querySelector('page-turn-book').goTo(0));
  await waitIn(page, 'the book at rest on its first spread', () => {
    const b = document.querySelector('page-turn-book');
    return !b.turn && b.spread === 0 && !b.pendingMove;
  });
  await sleep(1200); // the rate meters' one-second windows empty
  const points = await page.evaluate(() => {
    const b = document.querySelector('page-turn-book');
    const { width: W, height: H } = b.sheet;
    return { a: b.clientPointOf(W - 0.002, 0.002), c: b.clientPointOf(-0.6 * W, 0.15 * H) };
  });
  const { a, c } = points;
  const before = await page.evaluate(() => ({ ...document.querySelector('page-turn-book').stats, ...window.__bench.longTasks }));
  const ws0 = { ...ws };
  await page.mouse.move(a.x, a.y);
  await page.mouse.down();
  const t0 = performance.now();
  for (let k = 1; k <= DRAG_STEPS; ++k) {
    await page.mouse.move(a.x + ((c.x - a.x) * k) / DRAG_STEPS, a.y + ((c.y - a.y) * k) / DRAG_STEPS);
    await sleep(DRAG_STEP_MS);
  }
  const seconds = (performance.now() - t0) / 1000;
  const after = await page.evaluate(() => {
    const s = document.querySelector('page-turn-book').stats;
    return { ...s, fps: s.framesPerSecond, gps: s.grabsPerSecond, ...window.__bench.longTasks };
  });
  const ws1 = { ...ws };
  await page.mouse.up();
  await waitIn(page, `the ${model} turn's end after the release`, () => !document.querySelector('page-turn-book').turn);
  const d = (k) => after[k] - before[k];
  if (d('grabsSent') < 10) throw new Error(`the ${model} drag sent only ${d('grabsSent')} grabs: the corner was not grabbed`);
  return {
    seconds,
    framesPerSecond: after.fps,
    grabsPerSecond: after.gps,
    rendersPerSecondWholeDrag: d('renders') / seconds,
    grabsPerSecondWholeDrag: d('grabsSent') / seconds,
    wsSentPerSecond: (ws1.sent - ws0.sent) / seconds,
    wsReceivedPerSecond: (ws1.received - ws0.received) / seconds,
    longTaskPercent: (100 * d('ms')) / (1000 * seconds),
    framesDrawn: d('framesDrawn'),
    framesDropped: d('framesDropped'),
    localPoses: d('localPoses'),
  };
}

// 4: bytes of a cold load ---------------------------------------------------

async function measureBytes(origin, compression, path = '/') {
  const browser = await openBrowser(compression ? {} : { extraHTTPHeaders: { 'Accept-Encoding': 'identity' } });
  try {
    const page = await browser.context.newPage();
    const pending = [];
    let failed = 0;
    page.on('requestfailed', () => { ++failed; });
    page.on('requestfinished', (req) => pending.push((async () => {
      const [sizes, res] = await Promise.all([req.sizes(), req.response()]);
      const headers = res ? await res.allHeaders() : {};
      const url = req.url();
      return {
        url, type: req.resourceType(), body: sizes.responseBodySize, headers: sizes.responseHeadersSize,
        encoding: headers['content-encoding'] ?? '',
        js: req.resourceType() === 'script' || /\.m?js(\?|$)/.test(new URL(url).pathname),
      };
    })()));
    await page.addInitScript(instrument);
    await page.goto(`${origin}${path}`, { timeout: WAIT_MS });
    if (path === '/') {
      await waitIn(page, 'the demo drawn at full resolution (byte count)', () => window.__bench?.marks.pageDrawnFull !== undefined);
    } else {
      // web/embed.html makes its element after importing the bundle: it is
      // waited for by its book and connection instead of the render hook.
      await waitIn(page, `${path}: the book loaded and connected (byte count)`, () => {
        const b = document.querySelector('page-turn-book');
        return !!b?.book && b.connectionState === 'ready';
      });
    }
    await sleep(IDLE_MS);
    const rows = await withTimeout(Promise.all(pending), WAIT_MS, 'the sizes of the responses');
    const sum = (xs, f) => xs.reduce((s, r) => s + f(r), 0);
    const js = rows.filter((r) => r.js);
    return {
      requests: rows.length,
      failed,
      bodyBytes: sum(rows, (r) => r.body),
      wireBytes: sum(rows, (r) => r.body + r.headers),
      jsBytes: sum(js, (r) => r.body),
      jsFiles: js.length,
      gzipped: rows.filter((r) => r.encoding).length,
      encodings: [...new Set(rows.map((r) => r.encoding).filter(Boolean))],
    };
  } finally {
    await browser.close();
  }
}

// The report ----------------------------------------------------------------

function git(...args) {
  try {
    return execFileSync('git', ['-C', repo, ...args], { encoding: 'utf8', stdio: ['ignore', 'pipe', 'ignore'] }).trim();
  } catch {
    return '';
  }
}

function chromiumVersion() {
  try {
    return execFileSync('/usr/bin/chromium', ['--version'], { encoding: 'utf8', stdio: ['ignore', 'pipe', 'ignore'], timeout: 10000 }).trim();
  } catch {
    return 'unknown';
  }
}

const figures = []; // { key, figure, unit, median, runs, what }

function figure(key, name, unit, runs, what, digits = 0) {
  const m = median(runs);
  figures.push({ key, figure: name, unit, median: +m.toFixed(digits), runs: runs.map((r) => +r.toFixed(digits)), what });
}

const fmt = (x, unit) => {
  if (unit === 'bytes') return x.toLocaleString('en-US');
  return String(x);
};

async function main() {
  if (skipReason) throw new Error(skipReason);
  const commit = git('rev-parse', '--short', 'HEAD') || 'unknown';
  const dirty = git('status', '--porcelain') !== '';
  const load = os.loadavg().map((x) => +x.toFixed(2));
  const date = new Date().toISOString();
  const cache = existsSync(CACHE_DIR);
  console.log('# pageturn viewer metrics');
  console.log('');
  console.log(`- commit: ${commit}${dirty ? ' (working tree has uncommitted changes)' : ''}`);
  console.log(`- date: ${date}`);
  console.log(`- load average (1, 5, 15 min): ${load.join(', ')} on ${os.cpus().length} CPUs`);
  console.log(`- browser: ${chromiumVersion()}, headless, --disable-gpu (WebGL in software), viewport ${VIEWPORT.width}×${VIEWPORT.height}`);
  console.log(`- server: ${path.relative(repo, binary)} serve${cache ? ' --cache-dir build/cache' : ' (no build/cache: no turn cache, no physical model)'}`);
  console.log(`- runs per figure: ${RUNS}${QUICK ? ' (--quick)' : ''}; the median is shown, the runs in brackets`);
  console.log('');

  const port = await freePort();
  server = await startServer(port, cache ? ['--cache-dir', CACHE_DIR] : []);
  const origin = `http://127.0.0.1:${port}`;

  // 1 + 2, per book: fresh browser per run.
  for (const book of await books(origin)) {
    const runs = [];
    for (let k = 0; k < RUNS; ++k) runs.push(await measureLoad(book));
    const pages = `${runs[0].pages} pages, ${runs[0].spreads} spreads`;
    figure(`${book.key}.bookLoadMs`, `${book.name}: manifest read (bookload), ms`, 'ms', runs.map((r) => r.marks.bookload),
      `navigation start to the element's 'bookload' event (${pages}${book.manifestBytes ? `, manifest ${(book.manifestBytes / 1024).toFixed(0)} KiB` : ''}); cold load, fresh profile`);
    figure(`${book.key}.firstPageDrawnMs`, `${book.name}: first page drawn, ms`, 'ms', runs.map((r) => r.marks.pageDrawn),
      'navigation start to the first scene.render() with every page of the opening spread holding its image (thumbnail or better)');
    figure(`${book.key}.firstPageFullMs`, `${book.name}: first page at full resolution, ms`, 'ms', runs.map((r) => r.marks.pageDrawnFull),
      'navigation start to the first scene.render() with the opening spread\'s full-size images');
    figure(`${book.key}.heapMB`, `${book.name}: JS heap, MB`, 'MB', runs.map((r) => r.heapUsed / 1e6),
      `CDP Runtime.getHeapUsage usedSize after the first page + ${IDLE_MS / 1000} s idle and a forced GC (totalSize ${(median(runs.map((r) => r.heapTotal)) / 1e6).toFixed(1)} MB; ${runs[0].textures} textures held)`, 1);
  }

  // 3: drags, default model and a physical one, in one page.
  const drags = await measureDrags(origin, RUNS);
  for (const [model, r] of Object.entries(drags.results)) {
    const key = `drag.${model}`;
    const label = `drag, ${model}${model === drags.defaultModel ? ' (default)' : ''}`;
    const secs = median(r.runs.map((x) => x.seconds)).toFixed(2);
    const source = /\((\w+)\)/.exec(r.status)?.[1] ?? 'live';
    figure(`${key}.framesPerSecond`, `${label}: frames per second`, 'per s', r.runs.map((x) => x.framesPerSecond),
      `stats.framesPerSecond (renders in the last second) at the end of a drag across the book by ${DRAG_STEPS} page.mouse moves ${DRAG_STEP_MS} ms apart, button down (each move waits for Chromium to take it: the drag took ${secs} s); poses served from ${source}`, 1);
    figure(`${key}.grabsPerSecond`, `${label}: grabs sent per second`, 'per s', r.runs.map((x) => x.grabsPerSecond),
      'stats.grabsPerSecond (grabs sent in the last second), same moment', 1);
    figure(`${key}.rendersPerSecondWholeDrag`, `${label}: renders per second, whole drag`, 'per s', r.runs.map((x) => x.rendersPerSecondWholeDrag),
      'cross-check: stats.renders counted over the whole drag / its duration', 1);
    figure(`${key}.wsSentPerSecond`, `${label}: WebSocket messages sent per second`, 'per s', r.runs.map((x) => x.wsSentPerSecond),
      `cross-check: playwright framesent during the drag / its duration (stats.grabsSent over the drag: ${median(r.runs.map((x) => x.grabsPerSecondWholeDrag)).toFixed(1)}/s)`, 1);
    figure(`${key}.wsReceivedPerSecond`, `${label}: WebSocket messages received per second`, 'per s', r.runs.map((x) => x.wsReceivedPerSecond),
      `playwright framereceived during the drag / its duration (pose frames drawn per drag: ${median(r.runs.map((x) => x.framesDrawn))}, dropped as stale: ${median(r.runs.map((x) => x.framesDropped))}, local poses: ${median(r.runs.map((x) => x.localPoses))})`, 1);
    figure(`${key}.longTaskPercent`, `${label}: main thread in long tasks, %`, '%', r.runs.map((x) => x.longTaskPercent),
      'PerformanceObserver \'longtask\' (tasks over 50 ms) summed over the drag / its duration: how busy the page\'s main thread was', 0);
  }

  // 4: bytes, with and without compression; a fresh browser each.
  for (const compression of [true, false]) {
    const runs = [];
    for (let k = 0; k < RUNS; ++k) runs.push(await measureBytes(origin, compression));
    const key = compression ? 'bytes.compressed' : 'bytes.identity';
    const how = compression ? 'Chromium\'s own Accept-Encoding' : '\'Accept-Encoding: identity\'';
    const enc = runs[0].gzipped ? `${runs[0].gzipped} responses with Content-Encoding ${runs[0].encodings.join(', ')}` : 'no response with a Content-Encoding';
    figure(`${key}.total`, `cold load of the demo, ${compression ? 'compressed' : 'uncompressed'}: bytes`, 'bytes', runs.map((r) => r.bodyBytes),
      `encoded response bodies of all ${runs[0].requests} HTTP requests until the first page + ${IDLE_MS / 1000} s (${how}; ${enc}; with headers ${median(runs.map((r) => r.wireBytes)).toLocaleString('en-US')} bytes; WebSocket not counted)`);
    figure(`${key}.js`, `cold load of the demo, ${compression ? 'compressed' : 'uncompressed'}: JS bytes`, 'bytes', runs.map((r) => r.jsBytes),
      `the same, the ${runs[0].jsFiles} JavaScript responses alone`);
    if (runs.some((r) => r.failed)) console.error(`# warning: ${runs.map((r) => r.failed).join('/')} failed requests in the ${key} runs`);
    if (!compression && runs.some((r) => r.gzipped)) console.error('# warning: responses were still compressed with Accept-Encoding: identity');
  }

  // 4b: the same for web/embed.html, which loads the one-file bundle
  // (scripts/bundle) instead of the modules and an import map.
  for (const compression of [true, false]) {
    const runs = [];
    for (let k = 0; k < RUNS; ++k) runs.push(await measureBytes(origin, compression, '/embed.html'));
    const key = compression ? 'bytes.embed.compressed' : 'bytes.embed.identity';
    const how = compression ? 'Chromium\'s own Accept-Encoding' : '\'Accept-Encoding: identity\'';
    figure(`${key}.total`, `cold load of web/embed.html (the bundle), ${compression ? 'compressed' : 'uncompressed'}: bytes`, 'bytes',
      runs.map((r) => r.bodyBytes),
      `encoded response bodies of all ${runs[0].requests} HTTP requests until the book is loaded and connected + ${IDLE_MS / 1000} s (${how}; WebSocket not counted)`);
    figure(`${key}.js`, `cold load of web/embed.html (the bundle), ${compression ? 'compressed' : 'uncompressed'}: JS bytes`, 'bytes',
      runs.map((r) => r.jsBytes), `the same, the ${runs[0].jsFiles} JavaScript responses alone`);
  }

  // The table.
  console.log('| Figure | Median | Runs | What was measured |');
  console.log('|---|---:|---|---|');
  for (const f of figures) {
    console.log(`| ${f.figure} | ${fmt(f.median, f.unit)} | ${f.runs.map((x) => fmt(x, f.unit)).join(', ')} | ${f.what} |`);
  }
  console.log('');
  const loadEnd = os.loadavg().map((x) => +x.toFixed(2));
  console.log(`Load average at the end (1, 5, 15 min): ${loadEnd.join(', ')}.`);
  if (!drags.physical) console.log(`Not measured: a physical model's drag (the server serves only ${drags.served.join(', ')}${cache ? '' : '; build/cache is missing'}).`);
  const out = {
    commit, dirty, date, loadavg: load, loadavgEnd: loadEnd, cpus: os.cpus().length, quick: QUICK, runs: RUNS, viewport: VIEWPORT,
    cacheDir: cache, models: { default: drags.defaultModel, physical: drags.physical, served: drags.served },
    figures: Object.fromEntries(figures.map((f) => [f.key, { median: f.median, unit: f.unit, runs: f.runs }])),
  };
  console.log(`JSON: ${JSON.stringify(out)}`);
}

// Run, always clean up, exit non-zero on failure. ---------------------------

const watchdog = setTimeout(async () => {
  console.error(`viewer_metrics: the whole run took over ${WHOLE_RUN_MS / 60000} min; giving up`);
  await cleanup();
  process.exit(2);
}, WHOLE_RUN_MS);
for (const sig of ['SIGINT', 'SIGTERM']) {
  process.once(sig, async () => {
    console.error(`viewer_metrics: ${sig}; stopping the browser and the server`);
    await cleanup();
    process.exit(130);
  });
}

let status = 0;
try {
  await main();
} catch (e) {
  console.error(`viewer_metrics: FAILED: ${e.message}`);
  if (server) console.error(`server log (last 2000 chars):\n${server.log().slice(-2000)}`);
  status = 1;
} finally {
  await cleanup();
  clearTimeout(watchdog);
}
process.exit(status);
