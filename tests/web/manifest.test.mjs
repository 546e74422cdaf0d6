// Unit tests of the viewer's manifest reader (web/src/manifest.js) over
// real-shaped IIIF Presentation 3.0 and 2.x manifests and plain image lists.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { readBook, imageUrl, thumbnailUrl, spreadOfPage, ManifestError } from '../../web/src/manifest.js';

const BASE = 'https://example.org/iiif/book1';

/** A 3.0 canvas in the shape of the IIIF cookbook's "book" recipes. */
function canvas3(n, { behavior, service = true, thumb = false, label = `f. ${n}` } = {}) {
  const body = {
    id: `${BASE}/image/p${n}/full/max/0/default.jpg`, type: 'Image', format: 'image/jpeg',
    width: 2000, height: 3000,
  };
  if (service) body.service = [{ id: `${BASE}/image/p${n}`, type: 'ImageService3', profile: 'level1' }];
  return {
    id: `${BASE}/canvas/p${n}`, type: 'Canvas', label: { en: [label] }, width: 2000, height: 3000,
    ...(behavior ? { behavior: [behavior] } : {}),
    ...(thumb ? { thumbnail: [{ id: `${BASE}/thumbs/p${n}.jpg`, type: 'Image', format: 'image/jpeg', width: 100, height: 150 }] } : {}),
    items: [{ id: `${BASE}/page/p${n}/1`, type: 'AnnotationPage', items: [{
      id: `${BASE}/annotation/p${n}-image`, type: 'Annotation', motivation: 'painting', body,
      target: `${BASE}/canvas/p${n}` }] }],
  };
}

function manifest3(canvases, extra = {}) {
  return { '@context': 'http://iiif.io/api/presentation/3/context.json', id: `${BASE}/manifest.json`,
    type: 'Manifest', label: { en: ['Book 1'] }, behavior: ['paged'], items: canvases, ...extra };
}

/** A 2.x canvas in the shape of e-codices / Bodleian manifests. */
function canvas2(n, { hint } = {}) {
  return {
    '@id': `${BASE}/canvas/c${n}`, '@type': 'sc:Canvas', label: `${n}r`, width: 1000, height: 1500,
    ...(hint ? { viewingHint: hint } : {}),
    images: [{ '@type': 'oa:Annotation', motivation: 'sc:painting', on: `${BASE}/canvas/c${n}`,
      resource: { '@id': `${BASE}/iiif2/c${n}/full/full/0/default.jpg`, '@type': 'dctypes:Image',
        format: 'image/jpeg', width: 1000, height: 1500,
        service: { '@context': 'http://iiif.io/api/image/2/context.json', '@id': `${BASE}/iiif2/c${n}`,
          profile: 'http://iiif.io/api/image/2/level2.json' } } }],
  };
}

function manifest2(canvases, seqExtra = {}, extra = {}) {
  return { '@context': 'http://iiif.io/api/presentation/2/context.json', '@id': `${BASE}/manifest2.json`,
    '@type': 'sc:Manifest', label: 'Book 2', viewingHint: 'paged', ...extra,
    sequences: [{ '@type': 'sc:Sequence', canvases, ...seqExtra }] };
}

const range = (n) => Array.from({ length: n }, (_, k) => k + 1);

test('3.0 paged: canvases in order, first alone as a recto, then pairs', () => {
  const b = readBook(manifest3(range(6).map((n) => canvas3(n))));
  assert.equal(b.version, 3);
  assert.equal(b.title, 'Book 1');
  assert.equal(b.direction, 'left-to-right');
  assert.equal(b.pages.length, 6);
  assert.deepEqual(b.pages.map((p) => p.label), range(6).map((n) => `f. ${n}`));
  assert.deepEqual(b.spreads.map((s) => [s.left?.page ?? null, s.right?.page ?? null]),
    [[null, 0], [1, 2], [3, 4], [5, null]]);
  assert.equal(b.pages[0].width, 2000);
  assert.equal(b.pages[0].image.service.version, 3);
});

test('3.0: non-paged canvases skipped, facing-pages alone, start honoured', () => {
  const items = [canvas3(1), canvas3(2), canvas3(3, { behavior: 'non-paged' }), canvas3(4, { behavior: 'facing-pages' }),
    canvas3(5), canvas3(6)];
  const b = readBook(manifest3(items, { start: { id: `${BASE}/canvas/p5`, type: 'Canvas' } }));
  assert.equal(b.skipped, 1);
  assert.deepEqual(b.pages.map((p) => p.id.split('/').pop()), ['p1', 'p2', 'p4', 'p5', 'p6']);
  // p2 waits for a recto but the fold-out comes first: p2 closes its spread alone.
  assert.deepEqual(b.spreads.map((s) => [s.left && [s.left.page, s.left.u0, s.left.u1], s.right && [s.right.page, s.right.u0, s.right.u1]]),
    [[null, [0, 0, 1]], [[1, 0, 1], null], [[2, 0, 0.5], [2, 0.5, 1]], [[3, 0, 1], [4, 0, 1]]]);
  assert.equal(b.start, 3);
  assert.equal(spreadOfPage(b.spreads, b.start), 3);
  // start as a SpecificResource
  const c = readBook(manifest3(items, { start: { type: 'SpecificResource', source: `${BASE}/canvas/p2` } }));
  assert.equal(c.start, 1);
});

test('3.0 right-to-left and individuals', () => {
  const b = readBook(manifest3(range(3).map((n) => canvas3(n)), { viewingDirection: 'right-to-left' }));
  assert.equal(b.direction, 'right-to-left');
  const i = readBook(manifest3(range(3).map((n) => canvas3(n)), { behavior: ['individuals'] }));
  assert.equal(i.behavior, 'individuals');
  assert.deepEqual(i.spreads.map((s) => [s.left, s.right?.page]), [[null, 0], [null, 1], [null, 2]]);
});

test('2.x: sequences[0].canvases, viewingHint, viewingDirection and startCanvas', () => {
  const canvases = [canvas2(1), canvas2(2), canvas2(3, { hint: 'non-paged' }), canvas2(4), canvas2(5, { hint: 'facing-pages' })];
  const b = readBook(manifest2(canvases, { viewingDirection: 'right-to-left', startCanvas: `${BASE}/canvas/c4` }));
  assert.equal(b.version, 2);
  assert.equal(b.title, 'Book 2');
  assert.equal(b.direction, 'right-to-left');
  assert.equal(b.behavior, 'paged');
  assert.deepEqual(b.pages.map((p) => p.label), ['1r', '2r', '4r', '5r']);
  assert.equal(b.start, 2);
  assert.equal(b.pages[3].facing, true);
  assert.equal(b.pages[0].image.service.version, 2);
  assert.equal(b.pages[0].image.service.id, `${BASE}/iiif2/c1`);
  assert.deepEqual(b.spreads.map((s) => s.pages), [[0], [1, 2], [3]]);
  // Drawn mirrored, so the fold-out's left half goes on the recto side.
  assert.deepEqual([b.spreads[2].left.u0, b.spreads[2].right.u0], [0.5, 0]);
});

test('2.x labels as language-tagged value arrays', () => {
  const c = canvas2(1);
  c.label = [{ '@value': 'Blatt 1', '@language': 'de' }, { '@value': 'Leaf 1', '@language': 'en' }];
  const b = readBook(manifest2([c], {}, { label: { '@value': 'Buch', '@language': 'de' } }));
  assert.equal(b.pages[0].label, 'Leaf 1');
  assert.equal(b.title, 'Buch');
});

test('missing optional fields: no label, size, behavior, thumbnail or service', () => {
  const bare = {
    '@context': 'http://iiif.io/api/presentation/3/context.json', id: 'https://x.org/m', type: 'Manifest',
    items: [1, 2, 3].map((n) => ({ id: `https://x.org/c${n}`, type: 'Canvas',
      items: [{ type: 'AnnotationPage', items: [{ type: 'Annotation', motivation: 'painting',
        body: { id: `img/${n}.png`, type: 'Image' } }] }] })),
  };
  const b = readBook(bare, { baseUrl: 'https://x.org/books/m.json' });
  assert.equal(b.title, 'Untitled');
  assert.deepEqual(b.pages.map((p) => p.label), ['1', '2', '3']);
  assert.equal(b.pages[0].width, undefined);
  assert.equal(b.pages[0].image.url, 'https://x.org/books/img/1.png'); // resolved against the manifest
  assert.equal(imageUrl(b.pages[0].image, 800), 'https://x.org/books/img/1.png'); // plain body: as is
  assert.equal(thumbnailUrl(b.pages[0]), undefined);
  assert.equal(b.behavior, 'paged');
  assert.equal(b.direction, 'left-to-right');
  // A canvas without any image is a blank page, not an error.
  bare.items[1].items = [];
  assert.equal(readBook(bare).pages[1].image, null);
});

test('Image API sizes: width as asked, capped by the image, level 0 from sizes, thumbnails first', () => {
  const b = readBook(manifest3([canvas3(1, { thumb: true }), canvas3(2)]));
  assert.equal(imageUrl(b.pages[0].image, 812.4), `${BASE}/image/p1/full/812,/0/default.jpg`);
  assert.equal(imageUrl(b.pages[0].image, 5000), `${BASE}/image/p1/full/max/0/default.jpg`);
  assert.equal(thumbnailUrl(b.pages[0]), `${BASE}/thumbs/p1.jpg`);
  assert.equal(thumbnailUrl(b.pages[1], 96), `${BASE}/image/p2/full/96,/0/default.jpg`);
  const c2 = readBook(manifest2([canvas2(1)]));
  assert.equal(imageUrl(c2.pages[0].image, 4000), `${BASE}/iiif2/c1/full/full/0/default.jpg`);
  const l0 = { url: 'https://x.org/i.jpg', width: 4000, service: { id: 'https://x.org/i', version: 3, level0: true,
    sizes: [{ width: 250 }, { width: 1000 }, { width: 500 }] } };
  assert.equal(imageUrl(l0, 600), 'https://x.org/i/full/1000,/0/default.jpg');
  assert.equal(imageUrl(l0, 9000), 'https://x.org/i/full/1000,/0/default.jpg');
  const capped = { width: 4000, service: { id: 'https://x.org/j', version: 3, level0: false, sizes: [], maxWidth: 1200 } };
  assert.equal(imageUrl(capped, 3000), 'https://x.org/j/full/1200,/0/default.jpg');
});

test('Choice bodies show their first item', () => {
  const c = canvas3(1);
  const img = c.items[0].items[0].body;
  c.items[0].items[0].body = { type: 'Choice', items: [img, { id: 'https://x.org/other.jpg', type: 'Image' }] };
  assert.equal(readBook(manifest3([c])).pages[0].image.url, img.id);
});

test('a plain list of image URLs', () => {
  const b = readBook(['a.jpg', 'b.jpg', 'c.jpg'], { baseUrl: 'https://x.org/list.json' });
  assert.equal(b.version, 'list');
  assert.deepEqual(b.pages.map((p) => p.image.url), ['a', 'b', 'c'].map((s) => `https://x.org/${s}.jpg`));
  assert.deepEqual(b.spreads.map((s) => s.pages), [[0], [1, 2]]);
  assert.equal(readBook(JSON.stringify(['https://x.org/z.png'])).pages.length, 1);
});

test('the committed demo manifests read as books', () => {
  const demo = JSON.parse(readFileSync(new URL('../../web/demo/manifest.json', import.meta.url)));
  const b = readBook(demo, { baseUrl: 'http://localhost/demo/manifest.json' });
  assert.ok(b.pages.length >= 24, 'a few dozen pages');
  assert.equal(b.skipped, 1);
  assert.ok(b.pages.some((p) => p.facing));
  assert.equal(b.pages[0].image.url, 'http://localhost/demo/pages/p001.svg');
  const rtl = readBook(JSON.parse(readFileSync(new URL('../../web/demo/manifest-rtl.json', import.meta.url))));
  assert.equal(rtl.direction, 'right-to-left');
  assert.equal(rtl.pages.length, b.pages.length);
});

test('a canvas\'s summary (3.0) or description (2.x) is its page\'s, tags removed; none is empty', () => {
  const c = canvas3(1);
  c.summary = { en: ['A map of <b>the</b> coast,  drawn\n in 1820'] };
  const b3 = readBook(manifest3([c, canvas3(2)]));
  assert.equal(b3.pages[0].summary, 'A map of the coast, drawn in 1820');
  assert.equal(b3.pages[1].summary, '');
  const d = canvas2(1);
  d.description = 'Folio 1 recto: an initial';
  const b2 = readBook(manifest2([d, canvas2(2)]));
  assert.equal(b2.pages[0].summary, 'Folio 1 recto: an initial');
  assert.equal(b2.pages[1].summary, '');
  const demo = readBook(JSON.parse(readFileSync(new URL('../../web/demo/manifest.json', import.meta.url))));
  assert.equal(demo.pages[0].summary, 'Title page, with a figure');
});

test('malformed input is refused with a clear message', () => {
  const cases = [
    ['{not json', /not valid JSON/],
    [null, /expected a JSON object or an array of image URLs, got null/],
    [42, /got number/],
    [{ hello: 'world' }, /not a IIIF Presentation manifest/],
    [{ '@context': 'http://iiif.io/api/presentation/3/context.json', type: 'Manifest' }, /no "items" array/],
    [{ '@context': 'http://iiif.io/api/presentation/2/context.json', '@type': 'sc:Manifest' }, /no "sequences"/],
    [{ '@type': 'sc:Manifest', sequences: [{}] }, /sequences\[0\] has no "canvases" array/],
    [manifest3([]), /has no canvases/],
    [manifest3([canvas3(1, { behavior: 'non-paged' })]), /every canvas is non-paged/],
    [manifest3([canvas3(1), 'oops']), /items\[1\] is not an object/],
    [manifest3([canvas3(1)], { viewingDirection: 'sideways' }), /viewingDirection "sideways"/],
    [[], /image list is empty/],
    [['a.jpg', 7], /image list entry 1 is not a URL string/],
  ];
  for (const [input, message] of cases) {
    assert.throws(() => readBook(input), (e) => e instanceof ManifestError && message.test(e.message) && e.message.startsWith('manifest: '),
      `${JSON.stringify(input)?.slice(0, 60)} -> ${message}`);
  }
});
