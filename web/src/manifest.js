/**
 * @file Reads a book from a IIIF Presentation manifest (3.0 or 2.x) or from a
 * plain list of image URLs, and lays it out as double-page spreads. Pure: no
 * DOM, no fetch; runs in node for the unit tests.
 *
 * What is read (IIIF Presentation 3.0, with the 2.x equivalents):
 * - canvases in order (`items` | `sequences[0].canvases`), each with its label,
 *   size, painting image (`items[0].items[*]` motivation painting | `images[0]`)
 *   and thumbnail;
 * - `behavior` (2.x `viewingHint`): `paged` (the first canvas alone as a recto)
 *   or `individuals` (every canvas alone), on the manifest; `non-paged` canvases
 *   are skipped; `facing-pages` canvases fill a spread alone;
 * - `viewingDirection` `right-to-left` (the book is mirrored: the first page is
 *   on the left and pages turn from left to right);
 * - `start` (2.x `startCanvas`);
 * - `structures`, the ranges of a table of contents (3.0 nested Ranges with
 *   Canvas items; 2.x ranges with `canvases` and `ranges`), as book.contents;
 * - images through the IIIF Image API (2 and 3) when the body has a service,
 *   at the size the screen needs; a plain image body is used as it is;
 * - the page's size in metres (book.physical) from a IIIF Physical Dimensions
 *   service of the first page's canvas or of the manifest (pagesize.js).
 */

import { physicalDimensions, physicalSize } from './pagesize.js';

/** A manifest that cannot be read; the message says what and where. */
export class ManifestError extends Error {
  constructor(message) {
    super(`manifest: ${message}`);
    this.name = 'ManifestError';
  }
}

const isObject = (x) => x !== null && typeof x === 'object' && !Array.isArray(x);
const asArray = (x) => (x === undefined || x === null ? [] : Array.isArray(x) ? x : [x]);
const idOf = (x) => (typeof x === 'string' ? x : isObject(x) ? x.id ?? x['@id'] : undefined);
const typeOf = (x) => (isObject(x) ? x.type ?? x['@type'] : undefined);

function resolveUrl(url, base) {
  if (typeof url !== 'string' || url === '') return undefined;
  try {
    return base ? new URL(url, base).href : new URL(url).href;
  } catch {
    return base ? undefined : url; // a relative URL with no base: leave it as it is
  }
}

/**
 * A label as one string: IIIF 3.0 language maps ({"en": ["…"]}, preferring
 * `preferred` languages, then "none", then any), 2.x strings, {"@value"} objects
 * or arrays of them.
 */
export function labelText(label, preferred = ['en']) {
  if (label === undefined || label === null) return undefined;
  if (typeof label === 'string') return label;
  if (typeof label === 'number') return String(label);
  if (Array.isArray(label)) {
    const parts = label.map((l) => labelText(l, preferred)).filter((s) => s !== undefined);
    if (!parts.length) return undefined;
    const lang = label.find((l) => isObject(l) && preferred.includes(l['@language']));
    return lang ? labelText(lang, preferred) : parts[0];
  }
  if (isObject(label)) {
    if ('@value' in label) return labelText(label['@value'], preferred);
    for (const key of [...preferred, 'none', ...Object.keys(label)]) {
      if (key in label) {
        const v = asArray(label[key]).filter((s) => typeof s === 'string');
        if (v.length) return v.join(' ');
      }
    }
  }
  return undefined;
}

/** Image API service of a body (3.0 `service` array or 2.x object), or null. */
function imageService(body, base) {
  for (const s of asArray(body.service)) {
    if (!isObject(s)) continue;
    const type = String(typeOf(s) ?? '');
    const ctx = String(s['@context'] ?? '');
    const profile = JSON.stringify(s.profile ?? '');
    let version = 0;
    if (type === 'ImageService3' || ctx.includes('image/3')) version = 3;
    else if (type === 'ImageService2' || type === 'ImageService1' || ctx.includes('image/2') ||
             ctx.includes('image/1') || profile.includes('iiif.io/api/image/')) version = 2;
    if (!version) continue;
    const id = resolveUrl(idOf(s), base);
    if (!id) continue;
    const sizes = asArray(s.sizes)
      .filter((z) => isObject(z) && Number.isFinite(z.width) && z.width > 0)
      .map((z) => ({ width: z.width, height: z.height }));
    const level0 = /level0/.test(profile);
    return {
      id: id.replace(/\/+$/, ''), version, sizes, level0,
      maxWidth: Number.isFinite(s.maxWidth) ? s.maxWidth : undefined,
      width: Number.isFinite(s.width) ? s.width : undefined,
      height: Number.isFinite(s.height) ? s.height : undefined,
    };
  }
  return null;
}

/** An image resource (a body) as {url, service, width, height}, or null. */
function imageOf(body, base) {
  if (!isObject(body)) return typeof body === 'string' ? { url: resolveUrl(body, base), service: null } : null;
  const type = typeOf(body);
  if (type === 'Choice' || type === 'oa:Choice') {
    // The first item (3.0 items; 2.x default) is the one shown.
    return imageOf(asArray(body.items)[0] ?? body.default ?? asArray(body.item)[0], base);
  }
  if (type === 'SpecificResource') return imageOf(body.source, base);
  const service = imageService(body, base);
  const url = resolveUrl(idOf(body), base);
  if (!url && !service) return null;
  return {
    url, service,
    width: Number.isFinite(body.width) ? body.width : service?.width,
    height: Number.isFinite(body.height) ? body.height : service?.height,
  };
}

function thumbnailOf(resource, base) {
  const t = asArray(resource.thumbnail)[0];
  return t === undefined ? null : imageOf(t, base);
}

const hints = (x) => asArray(x).filter((s) => typeof s === 'string');

function canvas3(canvas, k, base) {
  if (!isObject(canvas)) throw new ManifestError(`items[${k}] is not an object`);
  let image = null;
  for (const page of asArray(canvas.items)) {
    if (!isObject(page)) continue;
    for (const anno of asArray(page.items)) {
      if (!isObject(anno)) continue;
      const motivation = asArray(anno.motivation);
      if (motivation.length && !motivation.includes('painting')) continue;
      image = imageOf(anno.body, base);
      if (image) break;
    }
    if (image) break;
  }
  return { id: idOf(canvas), label: labelText(canvas.label), width: canvas.width, height: canvas.height,
    behavior: hints(canvas.behavior), image, thumbnail: thumbnailOf(canvas, base), summary: labelText(canvas.summary),
    physdim: physicalDimensions(canvas.service) };
}

function canvas2(canvas, k, base) {
  if (!isObject(canvas)) throw new ManifestError(`sequences[0].canvases[${k}] is not an object`);
  let image = null;
  for (const anno of asArray(canvas.images)) {
    if (!isObject(anno)) continue;
    image = imageOf(anno.resource, base);
    if (image) break;
  }
  return { id: idOf(canvas), label: labelText(canvas.label), width: canvas.width, height: canvas.height,
    behavior: hints(canvas.viewingHint), image, thumbnail: thumbnailOf(canvas, base), summary: labelText(canvas.description),
    physdim: physicalDimensions(canvas.service) };
}

/** True for a IIIF Presentation 2.x manifest, false for 3.0; throws otherwise. */
function presentationVersion(m) {
  const ctx = JSON.stringify(m['@context'] ?? '');
  const type = typeOf(m);
  if (ctx.includes('presentation/3') || type === 'Manifest') return 3;
  if (ctx.includes('presentation/2') || ctx.includes('presentation/1') || type === 'sc:Manifest') return 2;
  if (Array.isArray(m.items)) return 3;
  if (Array.isArray(m.sequences)) return 2;
  throw new ManifestError('not a IIIF Presentation manifest (no @context, type "Manifest" or "sc:Manifest", items or sequences)');
}

/**
 * Reads a book.
 * @param {unknown} input a parsed IIIF manifest (3.0 or 2.x), or an array of
 *   image URLs (strings), or a JSON string of either.
 * @param {{baseUrl?:string}} [options] URL against which relative ids resolve
 * @returns {Book} see layoutSpreads for `spreads`
 *
 * @typedef {{url?:string, service:null|{id:string, version:number, sizes:{width:number,height?:number}[],
 *   level0:boolean, maxWidth?:number, width?:number, height?:number}, width?:number, height?:number}} ImageSource
 * @typedef {{index:number, id?:string, label:string, width:number, height:number,
 *   image:ImageSource|null, thumbnail:ImageSource|null, facing:boolean, summary:string}} Page
 *   (summary: the canvas's IIIF 3.0 summary or 2.x description, tags removed; '' when none)
 * @typedef {{title:string, direction:'left-to-right'|'right-to-left', behavior:'paged'|'individuals',
 *   pages:Page[], skipped:number, start:number, spreads:Spread[], version:number|'list'}} Book
 * @throws {ManifestError} for input that is not a book
 */
export function readBook(input, options = {}) {
  const base = options.baseUrl;
  let m = input;
  if (typeof m === 'string') {
    try {
      m = JSON.parse(m);
    } catch (e) {
      throw new ManifestError(`not valid JSON (${e.message})`);
    }
  }
  if (Array.isArray(m)) return readImageList(m, options);
  if (!isObject(m)) throw new ManifestError(`expected a JSON object or an array of image URLs, got ${m === null ? 'null' : typeof m}`);

  const version = presentationVersion(m);
  let raw;
  let behavior;
  let direction;
  let startId;
  if (version === 3) {
    if (!Array.isArray(m.items)) throw new ManifestError('IIIF 3.0 manifest has no "items" array of canvases');
    raw = m.items.map((c, k) => canvas3(c, k, base));
    behavior = hints(m.behavior);
    direction = m.viewingDirection;
    startId = idOf(typeOf(m.start) === 'SpecificResource' ? m.start.source : m.start);
  } else {
    if (!Array.isArray(m.sequences) || !m.sequences.length) {
      throw new ManifestError('IIIF 2.x manifest has no "sequences"');
    }
    const seq = m.sequences[0];
    if (!isObject(seq) || !Array.isArray(seq.canvases)) {
      throw new ManifestError('IIIF 2.x manifest: sequences[0] has no "canvases" array');
    }
    raw = seq.canvases.map((c, k) => canvas2(c, k, base));
    behavior = [...hints(m.viewingHint), ...hints(seq.viewingHint)];
    direction = seq.viewingDirection ?? m.viewingDirection;
    startId = idOf(seq.startCanvas ?? m.startCanvas);
  }
  if (direction !== undefined && !['left-to-right', 'right-to-left', 'top-to-bottom', 'bottom-to-top'].includes(direction)) {
    throw new ManifestError(`viewingDirection ${JSON.stringify(direction)} is not a IIIF viewing direction`);
  }
  const pages = [];
  let skipped = 0;
  let start = 0;
  for (const c of raw) {
    if (c.behavior.includes('non-paged')) {
      ++skipped;
      continue;
    }
    if (startId !== undefined && c.id === startId) start = pages.length;
    pages.push(finishPage(c, pages.length));
  }
  if (!pages.length) {
    throw new ManifestError(raw.length ? 'every canvas is non-paged: nothing to show' : 'the manifest has no canvases');
  }
  const book = {
    version,
    title: labelText(m.label) ?? 'Untitled',
    direction: direction === 'right-to-left' ? 'right-to-left' : 'left-to-right',
    behavior: behavior.includes('individuals') ? 'individuals' : 'paged',
    pages, skipped, start,
  };
  book.spreads = layoutSpreads(book);
  book.contents = readContents(m, version, pages);
  // The page's size in metres from the first single page's Physical Dimensions
  // service (its canvas's, else the manifest's); null without one.
  const manifestDims = physicalDimensions(m.service);
  const firstIndex = pages.findIndex((p) => !p.facing);
  const first = raw.filter((c) => !c.behavior.includes('non-paged'))[firstIndex];
  book.physical = first ? physicalSize(pages[firstIndex].width, pages[firstIndex].height, first.physdim ?? manifestDims) : null;
  return book;
}

/** At most this many entries and this depth of a table of contents are read. */
const MAX_CONTENTS = 2000;
const MAX_DEPTH = 8;

/**
 * The table of contents of a manifest: [{label, page, depth}] in reading order,
 * page the index (into @p pages) of the range's first canvas that is a page,
 * depth its nesting (0 at the top). Ranges without a label or without any such
 * canvas are left out (their children are kept), as are 3.0 ranges marked
 * `no-nav`; a 2.x range with viewingHint `top` is the root, not an entry. A
 * malformed `structures` gives no contents, never an error: the book still reads.
 */
export function readContents(m, version, pages) {
  const structures = asArray(m.structures).filter(isObject);
  if (!structures.length) return [];
  const pageOf = new Map(pages.map((p, k) => [p.id, k]));
  const out = [];
  const seen = new Set();
  if (version === 3) {
    const canvasIds = (range, depth, acc) => {
      if (depth > MAX_DEPTH) return acc;
      for (const item of asArray(range.items)) {
        if (!isObject(item) && typeof item !== 'string') continue;
        const type = typeOf(item);
        if (type === 'Range') canvasIds(item, depth + 1, acc);
        else acc.push(idOf(type === 'SpecificResource' ? item.source : item));
      }
      return acc;
    };
    const walk = (range, depth) => {
      if (out.length >= MAX_CONTENTS || depth > MAX_DEPTH || seen.has(range)) return;
      seen.add(range);
      const nav = !hints(range.behavior).includes('no-nav');
      const label = labelText(range.label);
      const first = canvasIds(range, 0, []).map((id) => pageOf.get(id)).find((k) => k !== undefined);
      const entry = nav && label !== undefined && first !== undefined;
      if (entry) out.push({ label, page: first, depth });
      for (const item of asArray(range.items)) if (isObject(item) && typeOf(item) === 'Range') walk(item, entry ? depth + 1 : depth);
    };
    for (const r of structures) walk(r, 0);
  } else {
    const byId = new Map(structures.map((r) => [idOf(r), r]));
    const children = new Set(structures.flatMap((r) => asArray(r.ranges).map(idOf)));
    const firstPage = (range, depth) => {
      if (depth > MAX_DEPTH) return undefined;
      const own = asArray(range.canvases).map((c) => pageOf.get(idOf(c))).find((k) => k !== undefined);
      if (own !== undefined) return own;
      for (const id of asArray(range.ranges).map(idOf)) {
        const r = byId.get(id);
        const k = r && firstPage(r, depth + 1);
        if (k !== undefined) return k;
      }
      return undefined;
    };
    const walk = (range, depth) => {
      if (out.length >= MAX_CONTENTS || depth > MAX_DEPTH || seen.has(range)) return;
      seen.add(range);
      const root = hints(range.viewingHint).includes('top');
      const label = labelText(range.label);
      const first = firstPage(range, 0);
      const entry = !root && label !== undefined && first !== undefined;
      if (entry) out.push({ label, page: first, depth });
      for (const id of asArray(range.ranges).map(idOf)) {
        const r = byId.get(id);
        if (r) walk(r, entry ? depth + 1 : depth);
      }
    };
    // The roots: a range marked top, else every range no other range lists.
    const tops = structures.filter((r) => hints(r.viewingHint).includes('top'));
    for (const r of tops.length ? tops : structures.filter((r) => !children.has(idOf(r)))) walk(r, 0);
  }
  return out;
}

function finishPage(c, index) {
  const w = Number.isFinite(c.width) && c.width > 0 ? c.width : c.image?.width;
  const h = Number.isFinite(c.height) && c.height > 0 ? c.height : c.image?.height;
  return {
    index, id: c.id, label: c.label ?? String(index + 1),
    width: Number.isFinite(w) && w > 0 ? w : undefined,
    height: Number.isFinite(h) && h > 0 ? h : undefined,
    image: c.image, thumbnail: c.thumbnail, facing: c.behavior.includes('facing-pages'),
    summary: (c.summary ?? '').replace(/<[^>]*>/g, ' ').replace(/\s+/g, ' ').trim(),
  };
}

/**
 * A book from a plain list of image URLs: each URL is one page, paged, left to
 * right, labelled by its number.
 * @param {string[]} urls
 */
export function readImageList(urls, options = {}) {
  if (!Array.isArray(urls) || !urls.length) throw new ManifestError('the image list is empty');
  const pages = urls.map((u, k) => {
    if (typeof u !== 'string' || !u.trim()) throw new ManifestError(`image list entry ${k} is not a URL string`);
    const url = resolveUrl(u.trim(), options.baseUrl);
    return { index: k, label: String(k + 1), image: { url, service: null }, thumbnail: null, facing: false, summary: '' };
  });
  const book = { version: 'list', title: options.title ?? 'Images', direction: 'left-to-right',
    behavior: 'paged', pages, skipped: 0, start: 0, physical: null };
  book.spreads = layoutSpreads(book);
  return book;
}

/**
 * Double-page spreads in the book's own frame: `left` is the verso side and
 * `right` the recto side as in a left-to-right book (a right-to-left book is
 * drawn mirrored). A slot is {page, u0, u1}: the page index and the horizontal
 * part of its image shown (a facing-pages canvas is split over both sides).
 * - paged: the first canvas alone on the right, then pairs;
 * - individuals: every canvas alone on the right;
 * - a facing-pages canvas always fills a spread alone (its image's left half
 *   on the left of the screen, whichever the direction).
 * @param {{pages:Page[], behavior:string, direction?:string}} book
 * @returns {{left:null|{page:number,u0:number,u1:number}, right:null|{page:number,u0:number,u1:number}, pages:number[]}[]}
 */
export function layoutSpreads(book) {
  const spreads = [];
  const slot = (page, u0 = 0, u1 = 1) => ({ page, u0, u1 });
  const push = (left, right) => {
    const pages = [];
    if (left) pages.push(left.page);
    if (right && !pages.includes(right.page)) pages.push(right.page);
    spreads.push({ left, right, pages });
  };
  let pending = null; // a verso waiting for its recto
  book.pages.forEach((p, k) => {
    if (p.facing) {
      if (pending !== null) push(slot(pending), null);
      pending = null;
      // The image's left half is on the left of the screen; a right-to-left
      // book is drawn mirrored, so there its left half is the recto side.
      if (book.direction === 'right-to-left') push(slot(k, 0.5, 1), slot(k, 0, 0.5));
      else push(slot(k, 0, 0.5), slot(k, 0.5, 1));
    } else if (book.behavior === 'individuals' || (k === 0 && !spreads.length)) {
      push(null, slot(k));
    } else if (pending === null) {
      // After a spread that ended on the right the next page is a verso.
      pending = k;
    } else {
      push(slot(pending), slot(k));
      pending = null;
    }
  });
  if (pending !== null) push(slot(pending), null);
  return spreads;
}

/** Index of the spread that shows page @p pageIndex (0 when none does). */
export function spreadOfPage(spreads, pageIndex) {
  const s = spreads.findIndex((sp) => sp.pages.includes(pageIndex));
  return s < 0 ? 0 : s;
}

/**
 * URL of an image at (about) @p pixelWidth pixels wide: through the Image API
 * when there is a service (a listed size for level 0 services; never wider
 * than the image or the service's maxWidth), else the plain URL.
 * @param {ImageSource} image
 * @param {number} pixelWidth
 */
export function imageUrl(image, pixelWidth) {
  if (!image) return undefined;
  const s = image.service;
  if (!s) return image.url;
  const want = Math.max(1, Math.round(pixelWidth));
  const full = s.version === 3 ? 'max' : 'full';
  if (s.sizes.length && (s.level0 || !Number.isFinite(pixelWidth))) {
    const sorted = [...s.sizes].sort((a, b) => a.width - b.width);
    const pick = sorted.find((z) => z.width >= want) ?? sorted[sorted.length - 1];
    return `${s.id}/full/${pick.width},/0/default.jpg`;
  }
  if (s.level0) return image.url ?? `${s.id}/full/${full}/0/default.jpg`;
  const natural = Math.min(image.width ?? Infinity, s.width ?? Infinity);
  const limit = Math.min(natural, s.maxWidth ?? Infinity);
  if (want < limit) return `${s.id}/full/${want},/0/default.jpg`;
  // As wide as allowed: the whole image, or the service's maxWidth when smaller.
  if (limit < natural) return `${s.id}/full/${limit},/0/default.jpg`;
  return `${s.id}/full/${full}/0/default.jpg`;
}

/** The thumbnail URL of a page: its own thumbnail, else a small Image API size, else undefined. */
export function thumbnailUrl(page, pixelWidth = 96) {
  if (page.thumbnail) return imageUrl(page.thumbnail, pixelWidth);
  if (page.image?.service) return imageUrl(page.image, pixelWidth);
  return undefined;
}
