// Where the reader is (web/src/navigation.js): the toolbar's count at both
// ends of a book with an unnumbered fold-out, the page box's numbers and
// labels, and the #page= fragment in and out.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { readBook } from '../../web/src/manifest.js';
import { pageCountText, findPage, pageFromFragment, fragmentWithPage } from '../../web/src/navigation.js';

const demo = readBook(readFileSync(fileURLToPath(new URL('../../web/demo/manifest.json', import.meta.url)), 'utf8'),
  { baseUrl: 'http://example.org/demo/manifest.json' });
const fold = demo.pages.findIndex((p) => p.label === 'Fold-out');

test('the count is right at both ends of the demo book', () => {
  assert.ok(fold > 0, 'the demo has an unnumbered fold-out');
  assert.equal(pageCountText(demo, demo.spreads[0]), `Page 1 of ${demo.pages.length}`);
  assert.equal(pageCountText(demo, demo.spreads[1]), `Pages 2–3 of ${demo.pages.length}`);
  const last = demo.spreads[demo.spreads.length - 1];
  const n = demo.pages.length;
  assert.equal(pageCountText(demo, last), `Pages 35–36 (${n - 1}–${n} of ${n})`);
});

test('the page box takes labels first, then positions, and refuses the rest', () => {
  assert.equal(findPage(demo, 'fold-out'), fold);
  assert.equal(findPage(demo, '  Fold-Out '), fold);
  assert.equal(findPage(demo, '1'), 0);
  // "20" is the label of the 21st image (after the fold-out), not the 20th.
  assert.equal(demo.pages[findPage(demo, '20')].label, '20');
  assert.equal(findPage(demo, '20'), 20);
  assert.equal(findPage(demo, '37'), 36, 'no page is labelled 37: the 37th image');
  for (const bad of ['', '0', '38', '-1', '1.5', 'nowhere', null]) assert.equal(findPage(demo, bad), null, bad);
});

test('#page= opens a page and follows the turns, keeping other parameters', () => {
  assert.equal(pageFromFragment(demo, '#page=5'), 4);
  assert.equal(pageFromFragment(demo, '#zoom=2&page=Fold-out'), fold);
  assert.equal(pageFromFragment(demo, 'page=Fold%2Dout'), fold);
  assert.equal(pageFromFragment(demo, '#page=%E0%A4%A'), null, 'a malformed escape');
  assert.equal(pageFromFragment(demo, '#pages=3'), null);
  assert.equal(pageFromFragment(demo, ''), null);
  assert.equal(fragmentWithPage(demo, '', 4), '#page=5');
  assert.equal(fragmentWithPage(demo, '#page=5&zoom=2', fold), '#page=Fold-out&zoom=2');
  for (let k = 0; k < demo.pages.length; ++k) assert.equal(pageFromFragment(demo, fragmentWithPage(demo, '#x=1', k)), k);
  // Labels a URL would have to escape, or that repeat, go by position.
  const book = { pages: [{ label: 'i' }, { label: 'Plate 1' }, { label: 'i' }] };
  assert.equal(fragmentWithPage(book, '', 1), '#page=2');
  assert.equal(fragmentWithPage(book, '', 2), '#page=3');
  assert.equal(pageFromFragment(book, '#page=Plate+1'), 1);
});
