// The page's physical size (web/src/pagesize.js and manifest.js): the
// page-size attribute's forms and refusals, and the IIIF Physical Dimensions
// service of a canvas or a manifest (3.0 and 2.x), in metres.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { parsePageSize, physicalDimensions, physicalSize } from '../../web/src/pagesize.js';
import { readBook } from '../../web/src/manifest.js';

test('page-size takes width x height and one unit', () => {
  assert.deepEqual(parsePageSize('148x210mm'), { width: 0.148, height: 0.21 });
  assert.deepEqual(parsePageSize('6x9in'), { width: 0.1524, height: 0.2286 });
  assert.deepEqual(parsePageSize(' 14.8 × 21 cm '), { width: 0.148, height: 0.21 });
  assert.deepEqual(parsePageSize('0.15x0.22m'), { width: 0.15, height: 0.22 });
  assert.deepEqual(parsePageSize('6X9IN'), { width: 0.1524, height: 0.2286 });
  for (const bad of ['', '148x210', '148mm', 'x210mm', '148x210 px', '-1x2cm', '148x210mm extra', '1e3x2mm']) {
    assert.throws(() => parsePageSize(bad), /page-size: expected WIDTHxHEIGHT/, bad);
  }
  assert.throws(() => parsePageSize('5x5mm'), /from 10 mm to 2 m/);
  assert.throws(() => parsePageSize('3x1m'), /from 10 mm to 2 m/);
});

test('a Physical Dimensions service gives the canvas its size in metres', () => {
  const v3 = { id: 'https://x/physdim', type: 'Service', profile: 'http://iiif.io/api/annex/services/physdim', physicalScale: 0.1, physicalUnits: 'mm' };
  const d = physicalDimensions([{ id: 'https://x/image', type: 'ImageService3' }, v3]);
  assert.equal(d.scale, 0.1);
  assert.deepEqual(physicalSize(1480, 2100, d), { width: 0.148, height: 0.21 });
  const v2 = { '@context': 'http://iiif.io/api/annex/services/physdim/1/context.json', profile: 'http://iiif.io/api/annex/services/physdim', physicalScale: 0.0025, physicalUnits: 'in' };
  assert.deepEqual(physicalSize(2400, 3600, physicalDimensions(v2)), { width: 0.1524, height: 0.2286 });
  assert.equal(physicalDimensions([{ profile: 'http://iiif.io/api/annex/services/physdim', physicalScale: 0.1, physicalUnits: 'furlong' }]), null);
  assert.equal(physicalDimensions([{ profile: 'http://iiif.io/api/annex/services/physdim', physicalScale: -1, physicalUnits: 'mm' }]), null);
  assert.equal(physicalDimensions(null), null);
  assert.equal(physicalSize(10, 10, d), null, '1 mm pages: outside what the server takes');
});

const canvas = (n, service) => ({
  id: `https://x/c${n}`, type: 'Canvas', width: 1480, height: 2100, ...(service ? { service: [service] } : {}),
  items: [{ id: `https://x/p${n}`, type: 'AnnotationPage', items: [{ id: `https://x/a${n}`, type: 'Annotation', motivation: 'painting',
    target: `https://x/c${n}`, body: { id: `https://x/i${n}.jpg`, type: 'Image', width: 1480, height: 2100 } }] }],
});
const physdim = { id: 'https://x/pd', type: 'Service', profile: 'http://iiif.io/api/annex/services/physdim', physicalScale: 0.1, physicalUnits: 'mm' };
const manifest = (items, extra = {}) => ({ '@context': 'http://iiif.io/api/presentation/3/context.json', id: 'https://x/m', type: 'Manifest',
  label: { en: ['b'] }, items, ...extra });

test('the book takes its page size from the first page\'s canvas, else the manifest, else none', () => {
  assert.deepEqual(readBook(manifest([canvas(1, physdim), canvas(2)])).physical, { width: 0.148, height: 0.21 });
  assert.deepEqual(readBook(manifest([canvas(1), canvas(2)], { service: [physdim] })).physical, { width: 0.148, height: 0.21 });
  assert.equal(readBook(manifest([canvas(1), canvas(2)])).physical, null);
});
