/**
 * @file The WebSocket session with the pageturn server (protocol/PROTOCOL.md,
 * normative): hello → ready, grabs → binary frames, model switches,
 * errors; reconnects with exponential backoff when the server is unreachable or
 * drops. One per book: no global state.
 *
 * Latest wins on the way up too: while an earlier message still waits in the
 * browser's send buffer (a slow uplink: `bufferedAmount` > 0), a new grab is held
 * instead of queued behind it, a newer one replaces it (counted in
 * `stats.coalesced`), and the one held is sent as soon as the buffer has drained.
 * Any other message (release, model) sends the held grab first, so the order of
 * what the server sees is kept.
 *
 * Lifecycle: connect(), disconnect(), dispose(). Events (EventTarget):
 * - 'state'  detail {state: 'connecting'|'ready'|'offline'|'closed', retryIn?, reason?}
 * - 'ready'  detail: the server's ready message
 * - 'frame'  detail: the decoded frame (frame.js)
 * - 'error'  detail: the server's error message, or {code:'bad_frame', message}
 */
import { decodeFrame, FrameError } from './frame.js';

/** The WebSocket URL for a `server` attribute: "", "ws://…", "http://…" or a host. */
export function serverUrl(server, location) {
  const loc = location ?? globalThis.location;
  if (!server) {
    const proto = loc.protocol === 'https:' ? 'wss:' : 'ws:';
    return `${proto}//${loc.host}/ws`;
  }
  let url = server.includes('://') ? server : `ws://${server}`;
  url = url.replace(/^http(s?):/, 'ws$1:');
  const u = new URL(url, loc.href);
  if (u.pathname === '/' || u.pathname === '') u.pathname = '/ws';
  return u.href;
}

export class Connection extends EventTarget {
  /**
   * @param {string} url WebSocket URL
   * @param {() => object} hello returns the hello message's fields (model, page, grid, …)
   */
  constructor(url, hello) {
    super();
    this.url = url;
    this.hello = hello;
    this.ws = null;
    this.state = 'closed';
    this.ready = null;
    this.retryMs = 500;
    this.maxRetryMs = 15000;
    this.timer = null;
    this.attempts = 0;
    this.stats = { grabs: 0, frames: 0, badFrames: 0, errors: 0, connects: 0, coalesced: 0 };
    this.wanted = false;
    this.held = null; // the newest grab, while the send buffer drains
    this.flushTimer = null;
    this.flushMs = 4;
  }

  #emit(type, detail) {
    this.dispatchEvent(new CustomEvent(type, { detail }));
  }

  #setState(state, extra = {}) {
    this.state = state;
    this.#emit('state', { state, ...extra });
  }

  connect() {
    this.wanted = true;
    if (this.ws) return;
    clearTimeout(this.timer);
    this.#setState('connecting');
    let ws;
    try {
      ws = new WebSocket(this.url);
    } catch (e) {
      this.#retry(String(e.message ?? e));
      return;
    }
    ws.binaryType = 'arraybuffer';
    this.ws = ws;
    ws.onopen = () => {
      ++this.attempts;
      this.sendHello();
    };
    ws.onmessage = (ev) => {
      if (typeof ev.data === 'string') this.#text(ev.data);
      else this.#binary(ev.data);
    };
    ws.onclose = (ev) => {
      if (this.ws !== ws) return;
      this.ws = null;
      this.ready = null;
      if (this.wanted) this.#retry(ev.reason || (ev.code === 1006 ? 'server unreachable' : `closed (${ev.code})`));
      else this.#setState('closed');
    };
    ws.onerror = () => { /* onclose follows and reconnects */ };
  }

  #retry(reason) {
    const delay = this.retryMs * (0.75 + 0.5 * Math.random());
    this.retryMs = Math.min(this.maxRetryMs, this.retryMs * 2);
    this.#setState('offline', { retryIn: delay, reason });
    this.timer = setTimeout(() => this.connect(), delay);
  }

  #text(data) {
    let msg;
    try {
      msg = JSON.parse(data);
    } catch {
      this.#emit('error', { code: 'bad_json', message: 'the server sent text that is not JSON' });
      return;
    }
    if (msg.type === 'ready') {
      this.ready = msg;
      this.retryMs = 500;
      ++this.stats.connects;
      this.#setState('ready');
      this.#emit('ready', msg);
    } else if (msg.type === 'error') {
      ++this.stats.errors;
      this.#emit('error', msg);
    } else if (msg.type === 'progress') {
      this.#emit('progress', msg);
    }
  }

  #binary(data) {
    try {
      const frame = decodeFrame(data);
      ++this.stats.frames;
      this.#emit('frame', frame);
    } catch (e) {
      ++this.stats.badFrames;
      this.#emit('error', { code: 'bad_frame', message: e instanceof FrameError ? e.message : String(e) });
    }
  }

  /**
   * Sends hello (again: a refused hello leaves the session open without
   * settings, PROTOCOL.md §3), with @p overrides over the element's fields.
   */
  sendHello(overrides = {}) {
    if (this.ws?.readyState !== 1) return false;
    this.ws.send(JSON.stringify({ type: 'hello', protocol: 1, encoding: 'q16', ...this.hello(), ...overrides }));
    return true;
  }

  /** True when grabs can be sent and answered. */
  get live() {
    return this.state === 'ready' && this.ws?.readyState === 1;
  }

  send(msg) {
    if (!this.live) return false;
    this.#sendHeld();
    this.ws.send(JSON.stringify(msg));
    return true;
  }

  grab(seq, x, y, corner) {
    if (!this.live) return false;
    const msg = { type: 'grab', seq, x, y, corner };
    if (this.held || this.ws.bufferedAmount > 0) {
      if (this.held) ++this.stats.coalesced;
      this.held = msg;
      this.#scheduleFlush();
      return true;
    }
    this.ws.send(JSON.stringify(msg));
    ++this.stats.grabs;
    return true;
  }

  /** Sends the held grab now, drained buffer or not (before another message). */
  #sendHeld() {
    const msg = this.held;
    if (!msg) return;
    this.held = null;
    clearTimeout(this.flushTimer);
    this.flushTimer = null;
    this.ws.send(JSON.stringify(msg));
    ++this.stats.grabs;
  }

  #scheduleFlush() {
    if (this.flushTimer !== null) return;
    this.flushTimer = setTimeout(() => {
      this.flushTimer = null;
      if (!this.held) return;
      if (!this.live) {
        this.held = null; // the session is gone: a new one starts from hello
        return;
      }
      if (this.ws.bufferedAmount > 0) this.#scheduleFlush();
      else this.#sendHeld();
    }, this.flushMs);
  }

  release(seq) {
    return this.send({ type: 'release', seq });
  }

  /** Switches the model (and optionally grid/page); the server answers ready. */
  model(fields) {
    return this.send({ type: 'model', ...fields });
  }

  disconnect() {
    this.wanted = false;
    clearTimeout(this.timer);
    clearTimeout(this.flushTimer);
    this.flushTimer = null;
    this.held = null;
    const ws = this.ws;
    this.ws = null;
    this.ready = null;
    if (ws) ws.close(1000, 'bye');
    this.#setState('closed');
  }

  dispose() {
    this.disconnect();
  }
}
