/**
 * The page's physical size, in metres, for the server's models: from the
 * element's `page-size` attribute, else the IIIF Physical Dimensions service
 * of the book's first page (or of its manifest), else none (the viewer then
 * takes the default page height and the image's proportions).
 *
 * IIIF Physical Dimensions (https://iiif.io/api/annex/services/#physical-dimensions):
 * a service with profile …/physdim (or that @context) whose `physicalScale`
 * times a canvas's width or height is its size in `physicalUnits` (mm, cm, in).
 */

/** Metres per unit. */
const UNITS = { mm: 0.001, cm: 0.01, m: 1, in: 0.0254 };
/** The sizes the server takes (models/core/sheet.hpp: 0.01 m to 2 m a side). */
export const MIN_SIDE_M = 0.01;
export const MAX_SIDE_M = 2;

const inRange = (w, h) => [w, h].every((x) => Number.isFinite(x) && x >= MIN_SIDE_M && x <= MAX_SIDE_M);
const round = (x) => +x.toFixed(4);

/**
 * "148x210mm", "6x9in", "14.8 x 21 cm", "0.15x0.22m" (width × height, one unit
 * at the end) as { width, height } in metres; throws Error naming the problem.
 */
export function parsePageSize(text) {
  const m = /^\s*(\d+(?:\.\d+)?)\s*[x×]\s*(\d+(?:\.\d+)?)\s*(mm|cm|m|in)\s*$/i.exec(String(text ?? ''));
  if (!m) throw new Error(`page-size: expected WIDTHxHEIGHT and a unit (mm, cm, m or in), like 148x210mm, got "${text}"`);
  const k = UNITS[m[3].toLowerCase()];
  const width = Number(m[1]) * k;
  const height = Number(m[2]) * k;
  if (!inRange(width, height)) {
    throw new Error(`page-size: each side must be from ${MIN_SIDE_M * 1000} mm to ${MAX_SIDE_M} m, got "${text}"`);
  }
  return { width: round(width), height: round(height) };
}

/** The Physical Dimensions service among @p services (3.0 array or 2.x object), or null. */
export function physicalDimensions(services) {
  for (const s of Array.isArray(services) ? services : services ? [services] : []) {
    if (!s || typeof s !== 'object') continue;
    const tag = `${s.profile ?? ''} ${JSON.stringify(s['@context'] ?? '')}`;
    if (!tag.includes('physdim')) continue;
    const scale = Number(s.physicalScale);
    const unit = UNITS[String(s.physicalUnits ?? '').toLowerCase()];
    if (Number.isFinite(scale) && scale > 0 && unit) return { scale, metres: scale * unit };
  }
  return null;
}

/**
 * The physical size of a canvas of @p width × @p height pixels (or canvas
 * units) with the service @p dims (physicalDimensions()), in metres; null when
 * it is missing or outside what the server takes.
 */
export function physicalSize(width, height, dims) {
  if (!dims || !(width > 0) || !(height > 0)) return null;
  const w = width * dims.metres;
  const h = height * dims.metres;
  return inRange(w, h) ? { width: round(w), height: round(h) } : null;
}
