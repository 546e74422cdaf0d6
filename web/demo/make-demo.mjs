#!/usr/bin/env node
/**
 * @file Generates the demo book: web/demo/pages/*.svg (text, a figure, page
 * numbers), web/demo/manifest.json (IIIF Presentation 3.0, paged, left to right,
 * with one facing-pages fold-out and one non-paged canvas) and
 * web/demo/manifest-rtl.json (IIIF Presentation 2.1, right to left).
 * Deterministic: running it again gives the same bytes. `node web/demo/make-demo.mjs`.
 */
import { mkdirSync, writeFileSync, readdirSync, rmSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const pagesDir = join(here, 'pages');
const PAGE_W = 1500; // canvas units: 0.15 m × 0.22 m at 10 units per mm
const PAGE_H = 2200;
const PAGE_COUNT = 36; // numbered pages, the fold-out is one more canvas
const FOLDOUT_AFTER = 14; // the fold-out comes after page 14

// A small deterministic generator so that the pages are the same on every run.
let state = 20261212;
const random = () => {
  state = (state * 1103515245 + 12345) % 2147483648;
  return state / 2147483648;
};
const WORDS = ('page turn paper sheet spine corner crease curl bend fold leaf book reader ' +
  'cylinder cone spring shell surface grid mesh model survey light shadow margin ink line ' +
  'motion gesture edge verso recto folio quire binding stiff supple weight gravity rest').split(' ');
const sentence = (n) => Array.from({ length: n }, () => WORDS[Math.floor(random() * WORDS.length)]).join(' ');
// A line of text that fits between the margins (about 0.55 em per character).
const textLine = (maxChars) => {
  let out = WORDS[Math.floor(random() * WORDS.length)];
  for (;;) {
    const w = WORDS[Math.floor(random() * WORDS.length)];
    if (out.length + 1 + w.length > maxChars) return out;
    out += ` ${w}`;
  }
};

const esc = (s) => s.replace(/&/g, '&amp;').replace(/</g, '&lt;');

function figure(kind, x, y, w, h, hue) {
  const parts = [`<rect x="${x}" y="${y}" width="${w}" height="${h}" fill="hsl(${hue},40%,96%)" stroke="#555" stroke-width="3"/>`];
  if (kind === 0) {
    // A bar chart.
    const n = 7;
    for (let k = 0; k < n; ++k) {
      const bh = (0.2 + 0.75 * random()) * (h - 60);
      const bx = x + 40 + k * ((w - 80) / n);
      parts.push(`<rect x="${bx.toFixed(0)}" y="${(y + h - 30 - bh).toFixed(0)}" width="${((w - 80) / n - 16).toFixed(0)}" height="${bh.toFixed(0)}" fill="hsl(${hue},55%,${40 + 5 * k}%)"/>`);
    }
  } else if (kind === 1) {
    // A curve: the bottom edge of a curling page, z against x.
    let d = '';
    for (let k = 0; k <= 40; ++k) {
      const t = k / 40;
      const px = x + 30 + t * (w - 60);
      const py = y + h - 30 - (h - 60) * Math.sin(Math.PI * t) * (0.6 + 0.4 * t);
      d += `${k ? 'L' : 'M'}${px.toFixed(0)},${py.toFixed(0)}`;
    }
    parts.push(`<path d="${d}" fill="none" stroke="hsl(${hue},60%,35%)" stroke-width="8"/>`);
  } else {
    // Circles.
    for (let k = 0; k < 6; ++k) {
      const r = 30 + random() * 90;
      const cx = x + r + random() * (w - 2 * r);
      const cy = y + r + random() * (h - 2 * r);
      parts.push(`<circle cx="${cx.toFixed(0)}" cy="${cy.toFixed(0)}" r="${r.toFixed(0)}" fill="hsl(${(hue + 40 * k) % 360},60%,60%)" fill-opacity="0.7"/>`);
    }
  }
  return parts.join('');
}

function pageSvg(n) {
  const recto = n % 2 === 1;
  const hue = (n * 37) % 360;
  const out = [`<svg xmlns="http://www.w3.org/2000/svg" width="${PAGE_W}" height="${PAGE_H}" viewBox="0 0 ${PAGE_W} ${PAGE_H}">`,
    `<rect width="${PAGE_W}" height="${PAGE_H}" fill="#fbf8f0"/>`,
    `<g font-family="DejaVu Serif, Georgia, serif" fill="#222">`];
  const margin = 150;
  out.push(`<text x="${recto ? PAGE_W - margin : margin}" y="110" font-size="40" text-anchor="${recto ? 'end' : 'start'}" fill="#777">${recto ? 'A Demonstration Book' : 'pageturn'}</text>`);
  let y = 230;
  const said = [];
  if (n === 1) said.push('Title page, with a figure');
  if (n === 1) {
    out.push(`<text x="${PAGE_W / 2}" y="700" font-size="110" text-anchor="middle">A Demonstration</text>`,
      `<text x="${PAGE_W / 2}" y="850" font-size="110" text-anchor="middle">Book</text>`,
      `<text x="${PAGE_W / 2}" y="1050" font-size="50" text-anchor="middle" fill="#555">generated for the pageturn viewer</text>`,
      figure(1, 400, 1250, 700, 450, 210));
  } else {
    if (n % 6 === 2) {
      said.push(`Chapter ${Math.floor(n / 6) + 1} begins`);
      out.push(`<text x="${margin}" y="${y + 60}" font-size="80">Chapter ${Math.floor(n / 6) + 1}</text>`);
      y += 160;
    }
    const figAt = n % 3 === 0 ? 3 + Math.floor(random() * 10) : -1;
    for (let line = 0; y < PAGE_H - 260; ++line) {
      if (line === figAt) {
        said.push(`Figure ${n}`);
        out.push(figure(n % 9 === 0 ? 1 : n % 2, margin, y, PAGE_W - 2 * margin, 560, hue),
          `<text x="${PAGE_W / 2}" y="${y + 620}" font-size="36" text-anchor="middle" font-style="italic">Figure ${n}. ${esc(sentence(4))}</text>`);
        y += 700;
        continue;
      }
      out.push(`<text x="${margin}" y="${y}" font-size="44">${esc(textLine(44 + Math.floor(random() * 5)))}</text>`);
      y += 64;
    }
  }
  out.push(`<text x="${recto ? PAGE_W - margin : margin}" y="${PAGE_H - 110}" font-size="56" text-anchor="${recto ? 'end' : 'start'}">${n}</text>`,
    '</g></svg>');
  summaries.set(n, said.join('; '));
  return out.join('\n') + '\n';
}

function foldoutSvg() {
  const w = 2 * PAGE_W;
  const out = [`<svg xmlns="http://www.w3.org/2000/svg" width="${w}" height="${PAGE_H}" viewBox="0 0 ${w} ${PAGE_H}">`,
    `<rect width="${w}" height="${PAGE_H}" fill="#f3efe2"/>`,
    `<g font-family="DejaVu Serif, Georgia, serif" fill="#222">`,
    `<text x="${w / 2}" y="200" font-size="90" text-anchor="middle">Fold-out: a map across both pages</text>`];
  for (let k = 0; k < 14; ++k) {
    const cx = 300 + random() * (w - 600);
    const cy = 450 + random() * (PAGE_H - 900);
    out.push(`<ellipse cx="${cx.toFixed(0)}" cy="${cy.toFixed(0)}" rx="${(80 + random() * 260).toFixed(0)}" ry="${(60 + random() * 160).toFixed(0)}" fill="hsl(${90 + k * 9},35%,${55 + k}%)" fill-opacity="0.6"/>`);
  }
  out.push(`<path d="M200,1900 C900,1300 2100,2000 2800,600" fill="none" stroke="#2a5599" stroke-width="14"/>`,
    `<text x="${w / 2}" y="${PAGE_H - 110}" font-size="48" text-anchor="middle" fill="#555">facing-pages canvas</text>`,
    '</g></svg>');
  return out.join('\n') + '\n';
}

function targetSvg() {
  const out = [`<svg xmlns="http://www.w3.org/2000/svg" width="${PAGE_W}" height="${PAGE_H}" viewBox="0 0 ${PAGE_W} ${PAGE_H}">`,
    `<rect width="${PAGE_W}" height="${PAGE_H}" fill="#fff"/>`];
  for (let k = 0; k < 10; ++k) out.push(`<rect x="${150 + k * 120}" y="900" width="120" height="400" fill="hsl(${k * 36},70%,50%)"/>`);
  out.push(`<text x="${PAGE_W / 2}" y="1500" font-family="DejaVu Sans, sans-serif" font-size="60" text-anchor="middle">colour target (non-paged)</text></svg>`);
  return out.join('\n') + '\n';
}

// Pages ------------------------------------------------------------------------

rmSync(pagesDir, { recursive: true, force: true });
mkdirSync(pagesDir, { recursive: true });
const canvases = [];
/** What each page shows, for its IIIF summary (a screen reader's description). */
const summaries = new Map();
const pad = (n) => String(n).padStart(3, '0');
for (let n = 1; n <= PAGE_COUNT; ++n) {
  writeFileSync(join(pagesDir, `p${pad(n)}.svg`), pageSvg(n));
  canvases.push({ file: `p${pad(n)}.svg`, label: String(n), width: PAGE_W, height: PAGE_H, summary: summaries.get(n) || 'Text' });
  if (n === FOLDOUT_AFTER) {
    writeFileSync(join(pagesDir, 'foldout.svg'), foldoutSvg());
    canvases.push({ file: 'foldout.svg', label: 'Fold-out', width: 2 * PAGE_W, height: PAGE_H, behavior: 'facing-pages',
      summary: 'A map across both pages' });
  }
}
writeFileSync(join(pagesDir, 'target.svg'), targetSvg());
canvases.push({ file: 'target.svg', label: 'Colour target', width: PAGE_W, height: PAGE_H, behavior: 'non-paged',
  summary: 'Ten colour patches' });

// The table of contents (IIIF structures): the title page, each chapter (it
// begins on every page n with n % 6 === 2), the fold-out inside its chapter.
const canvasNo = (file) => canvases.findIndex((c) => c.file === file) + 1;
const chapters = [];
for (let n = 2; n <= PAGE_COUNT; n += 6) {
  const last = Math.min(PAGE_COUNT, n + 5);
  const files = [];
  for (let k = n; k <= last; ++k) {
    files.push(`p${pad(k)}.svg`);
    if (k === FOLDOUT_AFTER) files.push('foldout.svg');
  }
  chapters.push({ label: `Chapter ${Math.floor(n / 6) + 1}`, files,
    sub: files.includes('foldout.svg') ? [{ label: 'Fold-out: a map', files: ['foldout.svg'] }] : [] });
}
const contents = [{ label: 'Title page', files: ['p001.svg'], sub: [] }, ...chapters];

// IIIF Presentation 3.0 (ids are relative to the manifest: the demo is served
// from whatever host runs it; the reader resolves them against the manifest URL).
const base = 'demo';
const manifest3 = {
  '@context': 'http://iiif.io/api/presentation/3/context.json',
  id: `${base}/manifest.json`,
  type: 'Manifest',
  label: { en: ['A Demonstration Book'] },
  summary: { en: ['Generated pages for the pageturn viewer: text, figures, page numbers, a fold-out.'] },
  behavior: ['paged'],
  viewingDirection: 'left-to-right',
  items: canvases.map((c, k) => ({
    id: `${base}/canvas/${k + 1}`,
    type: 'Canvas',
    label: { none: [c.label] },
    summary: { en: [c.summary] },
    width: c.width,
    height: c.height,
    ...(c.behavior ? { behavior: [c.behavior] } : {}),
    // The page's own SVG scales to any size: it is its thumbnail too.
    thumbnail: [{ id: `pages/${c.file}`, type: 'Image', format: 'image/svg+xml', width: 150, height: 220 }],
    items: [{
      id: `${base}/canvas/${k + 1}/page`,
      type: 'AnnotationPage',
      items: [{
        id: `${base}/canvas/${k + 1}/image`,
        type: 'Annotation',
        motivation: 'painting',
        body: { id: `pages/${c.file}`, type: 'Image', format: 'image/svg+xml', width: c.width, height: c.height },
        target: `${base}/canvas/${k + 1}`,
      }],
    }],
  })),
  structures: contents.map((r, k) => ({
    id: `${base}/range/${k + 1}`,
    type: 'Range',
    label: { en: [r.label] },
    // In reading order: a canvas of a sub-range is given as that range.
    items: r.files.map((f) => {
      const j = r.sub.findIndex((sub) => sub.files.includes(f));
      if (j < 0) return { id: `${base}/canvas/${canvasNo(f)}`, type: 'Canvas' };
      return { id: `${base}/range/${k + 1}.${j + 1}`, type: 'Range', label: { en: [r.sub[j].label] },
        items: r.sub[j].files.map((g) => ({ id: `${base}/canvas/${canvasNo(g)}`, type: 'Canvas' })) };
    }),
  })),
};
writeFileSync(join(here, 'manifest.json'), JSON.stringify(manifest3, null, 1) + '\n');

// IIIF Presentation 2.1, right to left, the same pages in the same reading order.
const manifest2 = {
  '@context': 'http://iiif.io/api/presentation/2/context.json',
  '@id': `${base}/manifest-rtl.json`,
  '@type': 'sc:Manifest',
  label: 'A Demonstration Book (right to left)',
  viewingHint: 'paged',
  sequences: [{
    '@type': 'sc:Sequence',
    viewingDirection: 'right-to-left',
    canvases: canvases.map((c, k) => ({
      '@id': `${base}/canvas/${k + 1}`,
      '@type': 'sc:Canvas',
      label: c.label,
      description: c.summary,
      width: c.width,
      height: c.height,
      ...(c.behavior ? { viewingHint: c.behavior } : {}),
      thumbnail: { '@id': `pages/${c.file}`, format: 'image/svg+xml', width: 150, height: 220 },
      images: [{
        '@type': 'oa:Annotation',
        motivation: 'sc:painting',
        resource: { '@id': `pages/${c.file}`, '@type': 'dctypes:Image', format: 'image/svg+xml', width: c.width, height: c.height },
        on: `${base}/canvas/${k + 1}`,
      }],
    })),
  }],
  structures: [
    { '@id': `${base}/range/0`, '@type': 'sc:Range', label: 'Contents', viewingHint: 'top',
      ranges: contents.map((r, k) => `${base}/range/${k + 1}`) },
    ...contents.flatMap((r, k) => [
      { '@id': `${base}/range/${k + 1}`, '@type': 'sc:Range', label: r.label,
        canvases: r.files.map((f) => `${base}/canvas/${canvasNo(f)}`),
        ranges: r.sub.map((sub, j) => `${base}/range/${k + 1}.${j + 1}`) },
      ...r.sub.map((sub, j) => ({ '@id': `${base}/range/${k + 1}.${j + 1}`, '@type': 'sc:Range', label: sub.label,
        canvases: sub.files.map((f) => `${base}/canvas/${canvasNo(f)}`) })),
    ]),
  ],
};
writeFileSync(join(here, 'manifest-rtl.json'), JSON.stringify(manifest2, null, 1) + '\n');
console.log(`wrote ${readdirSync(pagesDir).length} pages, manifest.json, manifest-rtl.json in ${here}`);
