// The table of contents of a manifest (web/src/manifest.js, readContents):
// the demo's IIIF 3.0 and 2.1 ranges give the same entries; nesting, ranges
// that begin with a sub-range, no-nav and top ranges, canvases that are not
// pages, and malformed structures (which give no contents, never an error).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { readBook } from '../../web/src/manifest.js';

const demo = (f) => readBook(readFileSync(fileURLToPath(new URL(`../../web/demo/${f}`, import.meta.url)), 'utf8'),
  { baseUrl: `http://example.org/demo/${f}` });

test('the demo\'s contents, from IIIF 3.0 and 2.1 alike', () => {
  const v3 = demo('manifest.json').contents;
  const v2 = demo('manifest-rtl.json').contents;
  assert.deepEqual(v3, v2);
  assert.deepEqual(v3.map((e) => e.label), ['Title page', 'Chapter 1', 'Chapter 2', 'Chapter 3', 'Fold-out: a map',
    'Chapter 4', 'Chapter 5', 'Chapter 6']);
  const book = demo('manifest.json');
  const fold = v3.find((e) => e.label.startsWith('Fold-out'));
  assert.equal(fold.depth, 1);
  assert.equal(book.pages[fold.page].label, 'Fold-out');
  assert.equal(book.pages[v3[3].page].label, '14', 'Chapter 3 begins on page 14, before its fold-out');
  assert.ok(book.pages.every((p) => p.thumbnail?.url?.endsWith('.svg')), 'every canvas has a thumbnail');
});

const canvas = (k) => ({ id: `c${k}`, type: 'Canvas', width: 10, height: 15,
  items: [{ type: 'AnnotationPage', items: [{ type: 'Annotation', motivation: 'painting', body: { id: `i${k}.jpg`, type: 'Image' } }] }] });
const v3 = (structures, extra = []) => ({ '@context': 'http://iiif.io/api/presentation/3/context.json', type: 'Manifest',
  label: { en: ['t'] }, items: [canvas(1), canvas(2), canvas(3), ...extra], structures });

test('IIIF 3.0 ranges: nesting, no-nav, unlabelled ranges, and canvases that are not pages', () => {
  const book = readBook(v3([
    { type: 'Range', label: { en: ['Part'] }, items: [
      { type: 'Range', label: { en: ['Hidden'] }, behavior: ['no-nav'], items: [{ id: 'c2', type: 'Canvas' }] },
      { type: 'Range', items: [{ type: 'Range', label: { en: ['Deep'] }, items: [{ type: 'SpecificResource', source: 'c3' }] }] },
    ] },
    { type: 'Range', label: { en: ['Nowhere'] }, items: [{ id: 'c9', type: 'Canvas' }] },
    { type: 'Range', label: { en: ['Plate'] }, items: [{ id: 'c4', type: 'Canvas' }] },
  ], [{ ...canvas(4), behavior: ['non-paged'] }])).contents;
  assert.deepEqual(book, [{ label: 'Part', page: 1, depth: 0 }, { label: 'Deep', page: 2, depth: 1 }]);
});

test('IIIF 2.x ranges: a top range is the root, children by id, roots found without one', () => {
  const c2 = (k) => ({ '@id': `c${k}`, '@type': 'sc:Canvas', width: 10, height: 15, images: [{ resource: { '@id': `i${k}.jpg` } }] });
  const m = (structures) => ({ '@context': 'http://iiif.io/api/presentation/2/context.json', '@type': 'sc:Manifest', label: 't',
    sequences: [{ canvases: [c2(1), c2(2), c2(3)] }], structures });
  const top = readBook(m([
    { '@id': 'r0', label: 'Contents', viewingHint: 'top', ranges: ['r1', 'r2'] },
    { '@id': 'r1', label: 'One', canvases: ['c1'] },
    { '@id': 'r2', label: 'Two', ranges: ['r3'] },
    { '@id': 'r3', label: 'Three', canvases: ['c3'] },
  ])).contents;
  assert.deepEqual(top, [{ label: 'One', page: 0, depth: 0 }, { label: 'Two', page: 2, depth: 0 }, { label: 'Three', page: 2, depth: 1 }]);
  const roots = readBook(m([{ '@id': 'a', label: 'A', canvases: ['c2'], ranges: ['b'] }, { '@id': 'b', label: 'B', canvases: ['c3'] }])).contents;
  assert.deepEqual(roots, [{ label: 'A', page: 1, depth: 0 }, { label: 'B', page: 2, depth: 1 }]);
  // A cycle of ranges ends.
  const cycle = readBook(m([{ '@id': 'a', label: 'A', canvases: ['c1'], ranges: ['b'] }, { '@id': 'b', label: 'B', canvases: ['c2'], ranges: ['a'] }])).contents;
  assert.ok(cycle.length <= 2);
});

test('malformed structures give no contents and the book still reads', () => {
  for (const bad of [null, 3, 'x', {}, [null, 1, 'r'], [{ type: 'Range', label: { en: ['x'] }, items: 'c1' }], [{ items: [null, 5] }]]) {
    const book = readBook(v3(bad));
    assert.equal(book.pages.length, 3);
    assert.ok(Array.isArray(book.contents), JSON.stringify(bad));
  }
  assert.deepEqual(readBook(v3(undefined)).contents, []);
});
