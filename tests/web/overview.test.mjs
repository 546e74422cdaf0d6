// The page overview's entries (web/src/overview.js): one per page in reading
// order, each with an accessible name, and the smallest image the book offers
// (its IIIF thumbnail, an Image API size, else the page's own image).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { readBook, readImageList } from '../../web/src/manifest.js';
import { overviewEntries } from '../../web/src/overview.js';

const demo = readFileSync(new URL('../../web/demo/manifest.json', import.meta.url), 'utf8');

test('the demo book: every page, its label, its own thumbnail', () => {
  const book = readBook(demo, { baseUrl: 'http://example.org/demo/manifest.json' });
  const e = overviewEntries(book);
  assert.equal(e.length, book.pages.length);
  assert.deepEqual(e.map((x) => x.page), book.pages.map((_, k) => k));
  for (const x of e) {
    assert.ok(x.src, `page ${x.page} has an image`);
    assert.match(x.name, /^Page \d+/);
  }
  const withThumbnail = book.pages.map((p, k) => [p, e[k]]).filter(([p]) => p.thumbnail);
  assert.ok(withThumbnail.length > 0, 'the demo manifest gives thumbnails');
  for (const [p, x] of withThumbnail) assert.equal(x.src, p.thumbnail.url);
});

test('an Image API service is asked for a small size; a plain image list falls back to the image', () => {
  const manifest = {
    '@context': 'http://iiif.io/api/presentation/3/context.json', id: 'http://x/m', type: 'Manifest',
    label: { en: ['t'] },
    items: [{ id: 'http://x/c1', type: 'Canvas', width: 1000, height: 1500, label: { en: ['iv'] },
      items: [{ id: 'http://x/p1', type: 'AnnotationPage', items: [{ id: 'http://x/a1', type: 'Annotation', motivation: 'painting', target: 'http://x/c1',
        body: { id: 'http://x/i1/full/max/0/default.jpg', type: 'Image', width: 1000, height: 1500,
          service: [{ id: 'http://x/i1', type: 'ImageService3', profile: 'level1', width: 1000, height: 1500 }] } }] }] }],
  };
  const [e] = overviewEntries(readBook(JSON.stringify(manifest), { baseUrl: 'http://x/m' }), 168);
  assert.equal(e.src, 'http://x/i1/full/168,/0/default.jpg');
  assert.equal(e.name, 'Page 1 (iv)', 'a label that is not the number is said with it');
  const list = overviewEntries(readImageList(['a.jpg', 'b.jpg'], { baseUrl: 'http://x/' }));
  assert.deepEqual(list.map((x) => [x.src, x.name]), [['http://x/a.jpg', 'Page 1'], ['http://x/b.jpg', 'Page 2']]);
});
