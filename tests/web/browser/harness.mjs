// Shared by the browser-side tests: where the pageturn binary is, starting and
// stopping the real `pageturn serve` on a free port, and Debian's Chromium.
import { spawn } from 'node:child_process';
import { existsSync, mkdtempSync, rmSync } from 'node:fs';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

export const repo = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../../..');
export const binaryDir = process.env.PAGETURN_BINARY_DIR || path.join(repo, 'build/release');
export const binary = path.join(binaryDir, 'pageturn');

/** false, or why the tests that need the server are skipped (only: no binary). */
export const skipReason = existsSync(binary)
  ? false
  : `pageturn binary not found at ${binary} (build it with scripts/build release, or set PAGETURN_BINARY_DIR)`;

export function freePort() {
  return new Promise((resolve, reject) => {
    const s = net.createServer();
    s.once('error', reject);
    s.listen(0, '127.0.0.1', () => {
      const { port } = s.address();
      s.close(() => resolve(port));
    });
  });
}

export const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

/**
 * Starts `pageturn serve --port <port> --web-root web` (and @p args) and waits
 * until it serves `/`.
 */
export async function startServer(port, args = []) {
  const child = spawn(binary, ['serve', '--port', String(port), '--web-root', path.join(repo, 'web'), ...args],
    { stdio: ['ignore', 'pipe', 'pipe'] });
  let log = '';
  child.stdout.on('data', (d) => { log += d; });
  child.stderr.on('data', (d) => { log += d; });
  let exited = null;
  child.on('exit', (code, signal) => { exited = { code, signal }; });
  for (let k = 0; k < 150; ++k) {
    if (exited) throw new Error(`pageturn serve exited (${JSON.stringify(exited)}): ${log}`);
    try {
      const res = await fetch(`http://127.0.0.1:${port}/`);
      if (res.ok) return { child, port, log: () => log };
    } catch { /* not listening yet */ }
    await sleep(100);
  }
  child.kill('SIGKILL');
  throw new Error(`pageturn serve did not answer on port ${port} within 15 s: ${log}`);
}

/** Stops a server started by startServer (SIGTERM, then SIGKILL after 5 s). */
export async function stopServer(server) {
  if (!server || server.child.exitCode !== null || server.child.signalCode) return;
  const done = new Promise((r) => server.child.once('exit', r));
  server.child.kill('SIGTERM');
  const timer = setTimeout(() => server.child.kill('SIGKILL'), 5000);
  await done;
  clearTimeout(timer);
}

/**
 * Debian's Chromium (/usr/bin/chromium, never a downloaded browser), headless, in
 * a fresh profile, driven by playwright-core; @p options go to the context
 * (hasTouch, isMobile, deviceScaleFactor for a phone). Returns { context, close() }.
 */
export async function launchChromium(viewport, options = {}) {
  const { chromium } = await import(path.join(repo, 'web/node_modules/playwright-core/index.mjs'));
  const userDir = mkdtempSync(path.join(os.tmpdir(), 'pageturn-chromium-'));
  const context = await chromium.launchPersistentContext(userDir, {
    executablePath: '/usr/bin/chromium', headless: true, viewport, ...options,
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
      '--disable-component-update', '--disable-sync', '--no-first-run'],
  });
  return {
    context,
    async close() {
      await context.close();
      rmSync(userDir, { recursive: true, force: true });
    },
  };
}
