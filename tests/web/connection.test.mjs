// Unit tests of the viewer's session (web/src/connection.js) against a fake
// WebSocket: what goes up, in which order, when the uplink is slow.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { Connection } from '../../web/src/connection.js';

/** Records what is sent; the test sets bufferedAmount and drives the events. */
class FakeSocket {
  static last = null;
  constructor(url) {
    this.url = url;
    this.readyState = 1;
    this.bufferedAmount = 0;
    this.sent = [];
    FakeSocket.last = this;
  }
  send(text) {
    this.sent.push(JSON.parse(text));
  }
  close() {
    this.readyState = 3;
  }
}

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

/** A Connection past hello/ready on a FakeSocket. */
function readyConnection() {
  globalThis.WebSocket = FakeSocket;
  const c = new Connection('ws://test/ws', () => ({ model: 'cone' }));
  c.connect();
  const ws = FakeSocket.last;
  ws.onopen();
  ws.onmessage({ data: JSON.stringify({ type: 'ready', model: 'cone' }) });
  assert.equal(c.live, true);
  ws.sent.length = 0; // the hello
  return { c, ws };
}

const seqs = (ws) => ws.sent.map((m) => `${m.type}:${m.seq}`);

test('a drained uplink sends every grab at once, in order', () => {
  const { c, ws } = readyConnection();
  for (let k = 1; k <= 5; ++k) assert.equal(c.grab(k, 0.01 * k, 0, 'bottom'), true);
  assert.deepEqual(seqs(ws), ['grab:1', 'grab:2', 'grab:3', 'grab:4', 'grab:5']);
  assert.equal(c.stats.grabs, 5);
  assert.equal(c.stats.coalesced, 0);
  c.dispose();
});

test('a slow uplink holds the newest grab and sends it once drained', async () => {
  const { c, ws } = readyConnection();
  ws.bufferedAmount = 2000; // an earlier message has not left yet
  for (let k = 1; k <= 5; ++k) assert.equal(c.grab(k, 0.01 * k, 0.002, 'bottom'), true);
  assert.deepEqual(ws.sent, [], 'nothing is queued behind the waiting message');
  assert.equal(c.stats.coalesced, 4);
  await sleep(30);
  assert.deepEqual(ws.sent, [], 'still waiting while the buffer is not drained');
  ws.bufferedAmount = 0;
  await sleep(30);
  assert.deepEqual(seqs(ws), ['grab:5']);
  assert.equal(ws.sent[0].x, 0.05);
  assert.equal(ws.sent[0].y, 0.002);
  assert.equal(ws.sent[0].corner, 'bottom');
  assert.equal(c.stats.grabs, 1);
  // Drained again: the next grab goes at once.
  c.grab(6, 0.1, 0, 'bottom');
  assert.deepEqual(seqs(ws), ['grab:5', 'grab:6']);
  c.dispose();
});

test('a release or model switch sends the held grab first', () => {
  const { c, ws } = readyConnection();
  ws.bufferedAmount = 100;
  c.grab(1, 0.1, 0, 'top');
  c.grab(2, 0.09, 0, 'top');
  c.release(3);
  assert.deepEqual(seqs(ws), ['grab:2', 'release:3']);
  c.grab(4, 0.08, 0, 'bottom');
  c.model({ model: 'cylinder' });
  assert.deepEqual(seqs(ws), ['grab:2', 'release:3', 'grab:4', 'model:undefined']);
  c.dispose();
});

test('a held grab is dropped when the session goes away', async () => {
  const { c, ws } = readyConnection();
  ws.bufferedAmount = 100;
  c.grab(1, 0.1, 0, 'bottom');
  ws.readyState = 3; // closed under it
  ws.bufferedAmount = 0;
  await sleep(30);
  assert.deepEqual(ws.sent, []);
  c.dispose();

  const second = readyConnection();
  second.ws.bufferedAmount = 100;
  second.c.grab(7, 0.1, 0, 'bottom');
  second.c.disconnect();
  second.ws.bufferedAmount = 0;
  await sleep(30);
  assert.deepEqual(second.ws.sent, [], 'disconnect() forgets the held grab');
});
