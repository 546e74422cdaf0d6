/**
 * @file Page images as three.js textures, loaded lazily: only the pages asked
 * for (the current spread and its neighbours), a thumbnail first when the book
 * has one, then the image at the size the screen needs (through the IIIF Image
 * API when the page has a service). Each image is drawn into a canvas of the
 * wanted size, so SVG pages are rasterised sharply and every texture has the
 * same shape. One store per book: no global state.
 */
import * as THREE from 'three';
import { imageUrl, thumbnailUrl } from './manifest.js';

const MAX_TEXTURE = 2048;

function loadImage(url) {
  return new Promise((resolve, reject) => {
    const img = new Image();
    img.crossOrigin = 'anonymous';
    img.decoding = 'async';
    img.onload = () => resolve(img);
    img.onerror = () => reject(new Error(`could not load ${url}`));
    img.src = url;
  });
}

export class TextureStore {
  /**
   * @param {object} book from readBook()
   * @param {() => void} onChange called when a texture got better
   */
  constructor(book, onChange) {
    this.book = book;
    this.onChange = onChange;
    this.entries = new Map(); // page index -> {texture, canvas, level, want, loading}
    this.failed = 0;
    this.loaded = 0;
  }

  #aspect(page) {
    return page.width && page.height ? page.height / page.width : 1.4667;
  }

  #entry(index) {
    let e = this.entries.get(index);
    if (e) return e;
    const page = this.book.pages[index];
    const canvas = document.createElement('canvas');
    const w = page.facing ? 256 : 128;
    canvas.width = w;
    canvas.height = Math.round((page.facing ? w / 2 : w) * this.#aspect(page) * (page.facing ? 1 : 1));
    const g = canvas.getContext('2d');
    g.fillStyle = '#fbf8f0';
    g.fillRect(0, 0, canvas.width, canvas.height);
    g.fillStyle = '#9a968c';
    g.font = '12px sans-serif';
    g.textAlign = 'center';
    g.fillText(`${page.label}`, canvas.width / 2, canvas.height / 2);
    const texture = new THREE.CanvasTexture(canvas);
    texture.colorSpace = THREE.SRGBColorSpace;
    texture.anisotropy = 4;
    e = { texture, canvas, level: 0, want: 0, loading: null };
    this.entries.set(index, e);
    return e;
  }

  /** The texture of a page (a placeholder until its image arrives). */
  texture(index) {
    return this.#entry(index).texture;
  }

  /**
   * Asks for a page at @p pixelWidth pixels (of one page side; a facing-pages
   * image is asked twice as wide). Starts the thumbnail, then the full image.
   */
  request(index, pixelWidth) {
    if (index === null || index === undefined || !this.book.pages[index]) return;
    const page = this.book.pages[index];
    const e = this.#entry(index);
    const want = Math.min(MAX_TEXTURE, Math.max(64, Math.round(pixelWidth * (page.facing ? 2 : 1))));
    if (e.level === 2 && e.want >= want * 0.8) return;
    if (e.loading) return;
    e.loading = this.#load(index, e, want).finally(() => { e.loading = null; });
  }

  async #load(index, e, want) {
    const page = this.book.pages[index];
    if (!page.image) return;
    try {
      if (e.level === 0) {
        const thumb = thumbnailUrl(page);
        if (thumb) {
          try {
            this.#draw(e, await loadImage(thumb), Math.min(want, 256), page);
            e.level = 1;
            this.onChange();
          } catch { /* the full image may still come */ }
        }
      }
      const url = imageUrl(page.image, want);
      const img = await loadImage(url);
      this.#draw(e, img, want, page);
      e.level = 2;
      e.want = want;
      ++this.loaded;
      this.onChange();
    } catch {
      ++this.failed;
    }
  }

  #draw(e, img, want, page) {
    const natural = img.naturalWidth || want;
    const w = Math.max(16, Math.min(want, MAX_TEXTURE, page.image?.service ? natural : want));
    const h = Math.max(16, Math.round(w * (img.naturalHeight && img.naturalWidth ? img.naturalHeight / img.naturalWidth : this.#aspect(page))));
    const canvas = document.createElement('canvas');
    canvas.width = w;
    canvas.height = Math.min(h, MAX_TEXTURE);
    const g = canvas.getContext('2d');
    g.fillStyle = '#ffffff';
    g.fillRect(0, 0, canvas.width, canvas.height);
    g.drawImage(img, 0, 0, canvas.width, canvas.height);
    // A new canvas of a new size needs a new GPU texture: swap the image.
    e.canvas = canvas;
    e.texture.image = canvas;
    e.texture.dispose();
    e.texture.needsUpdate = true;
  }

  /** Frees pages far from the ones in @p keep (page indices). */
  trim(keep) {
    for (const [index, e] of this.entries) {
      if (!keep.has(index) && !e.loading) {
        e.texture.dispose();
        this.entries.delete(index);
      }
    }
  }

  dispose() {
    for (const e of this.entries.values()) e.texture.dispose();
    this.entries.clear();
  }
}
