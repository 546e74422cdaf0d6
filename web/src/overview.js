/**
 * The page overview: every page of the book as a small image to jump to.
 * Pure helpers (what each entry shows and where it goes) and the panel itself,
 * a list of buttons whose images are requested only as they scroll into view
 * (an IntersectionObserver on the panel), so a 500-page book costs the dozen
 * thumbnails on screen, not 500.
 */
import { imageUrl, thumbnailUrl } from './manifest.js';

/** CSS px a thumbnail is drawn wide; images are asked for at twice that (high-density screens). */
export const THUMB_PX = 84;

/**
 * One entry per page, in reading order: { page, label, name, src }. src is the
 * page's IIIF thumbnail, else a small Image API size, else the page's own
 * image (a plain image has no smaller size); name says the page's number and,
 * when it differs, its label (the thumbnail's tooltip).
 */
export function overviewEntries(book, pixelWidth = 2 * THUMB_PX) {
  return book.pages.map((p, k) => ({
    page: k,
    label: p.label,
    name: p.label && p.label !== String(k + 1) ? `Page ${k + 1} (${p.label})` : `Page ${k + 1}`,
    src: thumbnailUrl(p, pixelWidth) ?? imageUrl(p.image, pixelWidth) ?? '',
  }));
}

/**
 * The overview panel inside @p root (a container the caller places over the
 * book). open(book, current) builds the list once per book and marks the
 * current pages; @p onPick(page) is called with the page chosen; close() hides it.
 */
export class OverviewPanel {
  constructor(root, onPick) {
    this.root = root;
    this.onPick = onPick;
    this.list = root.querySelector('ul');
    this.book = null;
    this.loaded = 0; // images whose src has been set
    this.observer = globalThis.IntersectionObserver
      ? new IntersectionObserver((entries) => this.#show(entries), { root, rootMargin: '200px 0px' })
      : null;
    this.list.addEventListener('click', (ev) => {
      const b = ev.target.closest?.('button[data-page]');
      if (b) this.onPick(Number(b.dataset.page));
    });
  }

  get isOpen() {
    return !this.root.hidden;
  }

  open(book, current) {
    if (book !== this.book) this.#build(book);
    let first = null;
    for (const b of this.list.querySelectorAll('button[data-page]')) {
      const on = current.includes(Number(b.dataset.page));
      if (on) b.setAttribute('aria-current', 'page');
      else b.removeAttribute('aria-current');
      if (on && !first) first = b;
    }
    this.root.hidden = false;
    first?.scrollIntoView({ block: 'center' });
    first?.focus({ preventScroll: true });
  }

  close() {
    this.root.hidden = true;
  }

  dispose() {
    this.observer?.disconnect();
  }

  #build(book) {
    this.book = book;
    this.loaded = 0;
    this.observer?.disconnect();
    const items = overviewEntries(book).map((e) => {
      const li = document.createElement('li');
      const b = document.createElement('button');
      b.type = 'button';
      b.dataset.page = String(e.page);
      // The name is the caption as shown, said as "Page …" (a name that is the
      // visible text, so that speech input finds the button by what it reads).
      const img = document.createElement('img');
      img.alt = '';
      img.decoding = 'async';
      img.dataset.src = e.src;
      const said = document.createElement('span');
      said.className = 'sr-only';
      said.textContent = 'Page ';
      const caption = document.createElement('span');
      caption.textContent = e.label;
      b.append(img, said, caption);
      b.title = e.name;
      li.append(b);
      return li;
    });
    this.list.replaceChildren(...items);
    for (const img of this.list.querySelectorAll('img')) {
      if (this.observer) this.observer.observe(img);
      else this.#load(img);
    }
  }

  #show(entries) {
    for (const e of entries) {
      if (!e.isIntersecting) continue;
      this.observer.unobserve(e.target);
      this.#load(e.target);
    }
  }

  #load(img) {
    if (img.getAttribute('src') || !img.dataset.src) return;
    img.src = img.dataset.src;
    ++this.loaded;
  }
}
