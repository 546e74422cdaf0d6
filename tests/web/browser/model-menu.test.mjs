// The viewer's model menu comes from the server's ready message only
// (ready.models, protocol/PROTOCOL.md §6.1): in real headless Chromium against
// the real `pageturn serve`, reached through a gate (a TCP relay in this test)
// that can hold the connection (before the first ready), pass it, or refuse it
// (no server reachable). Before a ready the menu holds one disabled entry: the
// model asked for, or the browser's own peel2d once no server answers.
// Skipped, with the reason printed, only when the pageturn binary is missing.
import { test, describe, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { createRequire } from 'node:module';
import net from 'node:net';
import path from 'node:path';
import { repo, skipReason as skip, freePort, sleep, startServer, stopServer, launchChromium } from './harness.mjs';


if (skip) console.log(`# SKIP model-menu browser tests: ${skip}`);

/** A TCP relay to @p target: 'hold' keeps new connections waiting, 'pass' relays, 'refuse' drops. */
async function gate(target) {
  const held = [];
  const open = new Set();
  let mode = 'hold';
  const relay = (sock) => {
    const up = net.connect(target, '127.0.0.1');
    open.add(sock);
    open.add(up);
    const drop = () => { sock.destroy(); up.destroy(); open.delete(sock); open.delete(up); };
    sock.on('error', drop).on('close', drop);
    up.on('error', drop).on('close', drop);
    sock.pipe(up);
    up.pipe(sock);
  };
  const server = net.createServer((sock) => {
    if (mode === 'refuse') sock.destroy();
    else if (mode === 'pass') relay(sock);
    else {
      held.push(sock);
      sock.on('error', () => {});
    }
  });
  const port = await new Promise((resolve) => server.listen(0, '127.0.0.1', () => resolve(server.address().port)));
  const refuse = () => {
    mode = 'refuse';
    for (const s of [...held.splice(0), ...open]) s.destroy();
    open.clear();
  };
  return {
    port,
    refuse,
    pass() { mode = 'pass'; for (const s of held.splice(0)) if (!s.destroyed) relay(s); },
    close: () => new Promise((r) => { refuse(); server.close(() => r()); }),
    held: () => held.filter((s) => !s.destroyed).length,
  };
}

describe('the model menu holds only what the server names in ready.models', { skip }, () => {
  let browser;
  let server;
  let context;
  let page;
  let served; // ready.models of the real server, read by a peer of our own
  const errors = [];

  /** The server's ready for a hello, over the npm `ws` peer (not the viewer's code). */
  async function serverReady(port) {
    const WebSocket = createRequire(path.join(repo, 'web/package.json'))('ws');
    const ws = new WebSocket(`ws://127.0.0.1:${port}/ws`);
    await new Promise((resolve, reject) => { ws.once('open', resolve); ws.once('error', reject); });
    const msg = new Promise((resolve, reject) => {
      const timer = setTimeout(() => reject(new Error('no ready within 10 s')), 10000);
      ws.once('message', (data) => { clearTimeout(timer); resolve(JSON.parse(String(data))); });
    });
    ws.send(JSON.stringify({ type: 'hello', protocol: 1, model: 'cone' }));
    const ready = await msg;
    ws.close();
    return ready;
  }

  /**
   * Opens the demo page, takes its book away and puts in one with @p attrs
   * instead; every content the menu takes (options, value, disabled) is recorded
   * in window.menus from the moment the element exists, before it is connected.
   * (A page of the server's own origin: Chromium's local-network-access checks
   * block a page fulfilled by the test from opening a WebSocket to 127.0.0.1.)
   */
  async function openBook(attrs) {
    await page.goto(`http://127.0.0.1:${server.port}/`);
    await page.waitForFunction(() => customElements.get('page-turn-book'), null, { timeout: 15000 });
    await page.evaluate((attrs) => {
      for (const old of document.querySelectorAll('page-turn-book')) old.remove();
      window.menus = [];
      const b = document.createElement('page-turn-book');
      for (const [k, v] of Object.entries(attrs)) b.setAttribute(k, v);
      const sel = b.shadowRoot.querySelector('select.model');
      const record = () => window.menus.push({ state: b.connectionState,
        options: [...sel.options].map((o) => ({ value: o.value, text: o.textContent })), value: sel.value, disabled: sel.disabled });
      new MutationObserver(record).observe(sel, { childList: true, attributes: true });
      document.querySelector('main').prepend(b);
      record();
    }, attrs);
    await page.waitForFunction(() => document.querySelector('page-turn-book')?.book, null, { timeout: 15000 });
  }

  const menu = () => page.evaluate(() => {
    const b = document.querySelector('page-turn-book');
    const sel = b.shadowRoot.querySelector('select.model');
    return { state: b.connectionState, options: [...sel.options].map((o) => ({ value: o.value, text: o.textContent })),
      value: sel.value, disabled: sel.disabled, ready: b.connection?.ready ?? null };
  });
  const values = (m) => m.options.map((o) => o.value);
  const waitState = (state, timeout = 20000) => page.waitForFunction((s) => document.querySelector('page-turn-book').connectionState === s, state, { timeout });

  /** Every menu shown so far named only models the server named, or the one model in use. */
  async function assertHistory(allowedUnconnected) {
    const menus = await page.evaluate(() => window.menus);
    assert.ok(menus.length > 0);
    for (const m of menus) {
      if (m.disabled && m.options.length === 1) {
        assert.ok(allowedUnconnected.includes(m.options[0].value), `an unconnected menu named ${m.options[0].value}: ${JSON.stringify(m)}`);
      } else {
        assert.equal(m.state, 'ready', `a menu of several models before ready: ${JSON.stringify(m)}`);
        for (const v of values(m)) assert.ok(served.includes(v), `menu offered ${v}, not in ready.models ${served}`);
      }
    }
    return menus;
  }

  before(async () => {
    server = await startServer(await freePort());
    served = (await serverReady(server.port)).models;
    assert.ok(Array.isArray(served) && served.length > 0, `the server's ready.models: ${served}`);
    console.log(`# the server's ready.models: ${served.join(', ')}`);
    browser = await launchChromium({ width: 1000, height: 760 });
    context = browser.context;
    page = await context.newPage();
    page.on('pageerror', (e) => errors.push(e.message));
  });

  after(async () => {
    await browser?.close();
    await stopServer(server);
  });

  test('the demo page: after ready the menu holds exactly the server\'s ready.models', async () => {
    await page.goto(`http://127.0.0.1:${server.port}/`);
    await page.waitForFunction(() => document.querySelector('page-turn-book')?.connectionState === 'ready', null, { timeout: 15000 });
    const m = await menu();
    assert.deepEqual(values(m), served);
    assert.deepEqual(values(m), m.ready.models, 'the ready the element itself received');
    assert.equal(m.value, 'cone', 'the model in force (index.html asks for cone)');
    assert.equal(m.disabled, served.length < 2);
    assert.deepEqual(errors, []);
  });

  test('held before ready: only the model asked for, disabled; then ready.models; refused: only peel2d', async () => {
    const g = await gate(server.port);
    try {
      await openBook({ manifest: 'demo/manifest.json', server: `127.0.0.1:${g.port}`, model: 'cylinder' });
      await sleep(600);
      let m = await menu();
      assert.equal(m.state, 'connecting');
      assert.ok(g.held() >= 1, 'the viewer\'s connection waits at the gate');
      assert.deepEqual(m.options, [{ value: 'cylinder', text: 'cylinder (connecting…)' }]);
      assert.equal(m.disabled, true);
      // Another model asked for while connecting: still just that one.
      await page.evaluate(() => document.querySelector('page-turn-book').setAttribute('model', 'peel3d'));
      m = await menu();
      assert.deepEqual(values(m), ['peel3d']);
      assert.equal(m.disabled, true);

      g.pass();
      await waitState('ready');
      m = await menu();
      assert.deepEqual(values(m), served, 'exactly the server\'s ready.models');
      assert.equal(m.value, m.ready.model);
      assert.equal(m.value, 'peel3d');
      assert.equal(m.disabled, served.length < 2);
      // Choosing another model from the menu: the server's ready keeps the same list.
      const other = served.find((x) => x !== 'peel3d');
      await page.evaluate((x) => {
        const sel = document.querySelector('page-turn-book').shadowRoot.querySelector('select.model');
        sel.value = x;
        sel.dispatchEvent(new Event('change'));
      }, other);
      await page.waitForFunction((x) => document.querySelector('page-turn-book').connection.ready?.model === x
        || document.querySelector('page-turn-book').shadowRoot.querySelector('.status').textContent.startsWith('Server:'), other, { timeout: 10000 });
      m = await menu();
      assert.deepEqual(values(m), served);

      // The server becomes unreachable: only the browser's peel2d, which turns the pages now.
      g.refuse();
      await waitState('offline');
      m = await menu();
      assert.deepEqual(m.options, [{ value: 'peel2d', text: 'peel2d (in this browser)' }]);
      assert.equal(m.disabled, true);
      // Still so while it retries (the backoff's connecting states).
      await sleep(1500);
      m = await menu();
      assert.deepEqual(values(m), ['peel2d']);

      // Reachable again: the viewer reconnects by itself and the list is the server's again.
      g.pass();
      await waitState('ready', 30000);
      m = await menu();
      assert.deepEqual(values(m), served);
      await assertHistory(['cylinder', 'peel3d', 'peel2d']);
      assert.deepEqual(errors, []);
    } finally {
      g.refuse();
      await page.goto('about:blank');
      await g.close();
    }
  });

  test('no server at all (a closed port, or server="none"): only peel2d (in this browser)', async () => {
    const closed = await freePort(); // nothing listens there
    await openBook({ manifest: 'demo/manifest.json', server: `127.0.0.1:${closed}`, model: 'cone' });
    await waitState('offline');
    let m = await menu();
    assert.deepEqual(m.options, [{ value: 'peel2d', text: 'peel2d (in this browser)' }]);
    assert.equal(m.disabled, true);
    // The browser's peel2d turns the page meanwhile.
    await page.evaluate(() => document.querySelector('page-turn-book').next());
    await page.waitForFunction(() => document.querySelector('page-turn-book').spread === 1, null, { timeout: 10000 });
    assert.ok(await page.evaluate(() => document.querySelector('page-turn-book').stats.localPoses > 0));
    await assertHistory(['cone', 'peel2d']);

    await openBook({ manifest: 'demo/manifest.json', server: 'none', model: 'cylinder' });
    m = await menu();
    assert.deepEqual(m.options, [{ value: 'peel2d', text: 'peel2d (in this browser)' }]);
    assert.equal(m.disabled, true);
    const menus = await assertHistory(['peel2d']);
    assert.ok(menus.every((x) => values(x).join() === 'peel2d'), `server="none" only ever showed peel2d: ${JSON.stringify(menus)}`);
    assert.deepEqual(errors, []);
  });
});
