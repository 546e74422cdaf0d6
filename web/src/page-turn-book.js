/**
 * @file `<page-turn-book manifest="…" server="…" model="…">`: a book from a
 * IIIF manifest (or a list of images) shown as a double-page spread whose pages
 * the reader turns by dragging a corner; the turning page's shape comes from the
 * pageturn server's models, streamed over a WebSocket, or from the browser's own
 * peel2d when the server cannot be reached.
 *
 * Attributes:
 *   manifest  URL of a IIIF Presentation 3.0/2.x manifest or of a JSON array of image URLs
 *   images    whitespace-separated image URLs (instead of manifest)
 *   server    WebSocket URL or host of the server ("" = this page's host, "none" = offline)
 *   model     the model to ask the server for (default cone); the model menu offers
 *             only what the server names in its ready message (ready.models)
 *   paper     paper stock (default office80)
 *   page-size the page's physical size, e.g. 148x210mm, 6x9in, 14.8x21cm (else the
 *             manifest's IIIF Physical Dimensions service, else 0.22 m high in the
 *             first image's proportions): the size the server's models bend
 *   theme     light or dark (default: the reader's prefers-color-scheme); the
 *             colours are CSS custom properties (--ptb-background, --ptb-bar,
 *             --ptb-text, --ptb-accent, …) an embedder may set
 *   url-sync  (boolean) open at the URL's `#page=N` or `#page=<label>` and keep
 *             it on the page shown (history.replaceState: no history entry per
 *             turn); for a page with one book
 *
 * API: next(), prev(), goTo(pageIndex), setZoom(k, at), toggleFullscreen(), openOverview(),
 * closeOverview(), properties spread, spreadCount,
 * pages, book, stats (counters, and grabsPerSecond / framesPerSecond over the last
 * second), connectionState, model. Events: 'bookload',
 * 'bookerror', 'pagechange' {spread, pages, labels}, 'turnstart'
 * {direction, source}, 'turnend' {direction, completed}, 'connection' {state}.
 * Everything lives on the element: two books on one page do not share state.
 */
import { readBook, readImageList, spreadOfPage } from './manifest.js';
import { BookScene } from './scene.js';
import { TextureStore } from './textures.js';
import { Connection, serverUrl } from './connection.js';
import { expandProfile, isNewerSeq, nextSeq } from './frame.js';
import { peel2dFrame, constrainCorner } from './peel2d.js';
import { cornerTarget } from './pointer.js';
import { MotionTrail, RateMeter, TapTracker, releaseTurn, DOUBLE_TAP_MS } from './gestures.js';
import { pageCountText, findPage, pageFromFragment, fragmentWithPage } from './navigation.js';
import { OverviewPanel } from './overview.js';
import { parsePageSize } from './pagesize.js';

const DEFAULT_PAGE = { width: 0.15, height: 0.22 };
/** Below this width (CSS px), or in a portrait viewport below SINGLE_PORTRAIT_PX, one page at a time. */
const SINGLE_BELOW_PX = 600;
const SINGLE_PORTRAIT_PX = 900;
/** The grid asked for while the book is off screen or its tab hidden. */
const PARKED_GRID = [4, 4];
/** A double tap or click zooms this many times into the point tapped (and back out). */
const DOUBLE_TAP_ZOOM = 2.5;

const STYLE = `
/* The colours an embedder may change (the pages keep their paper). */
:host {
  --ptb-background: #e9e6df; --ptb-bar: #f6f4ef; --ptb-text: #222; --ptb-muted: #555;
  --ptb-border: #b9b2a4; --ptb-rule: #d8d3c8; --ptb-control: #fff; --ptb-accent: #3b6fd8;
  --ptb-warning: #a3400b; --ptb-error: #7a1f12;
  display: block; position: relative; min-height: 240px; aspect-ratio: 3 / 2; max-height: 100svh;
  font: 14px system-ui, sans-serif; color: var(--ptb-text); outline: none; color-scheme: light; }
/* Dark: the reader's preference, or theme="dark"; theme="light" keeps it light. */
@media (prefers-color-scheme: dark) {
  :host(:not([theme="light"])) {
    --ptb-background: #1d1f22; --ptb-bar: #2a2c30; --ptb-text: #e8e6e1; --ptb-muted: #b4b0a8;
    --ptb-border: #5b5f66; --ptb-rule: #3a3d42; --ptb-control: #34373c; --ptb-accent: #7fa6ff;
    --ptb-warning: #f0a070; --ptb-error: #ff9a8a; color-scheme: dark; }
}
:host([theme="dark"]) {
  --ptb-background: #1d1f22; --ptb-bar: #2a2c30; --ptb-text: #e8e6e1; --ptb-muted: #b4b0a8;
  --ptb-border: #5b5f66; --ptb-rule: #3a3d42; --ptb-control: #34373c; --ptb-accent: #7fa6ff;
  --ptb-warning: #f0a070; --ptb-error: #ff9a8a; color-scheme: dark; }
:host(:fullscreen) { aspect-ratio: auto; max-height: none; width: 100vw; height: 100vh; }
:host(:fullscreen) .frame { border-radius: 0; }
/* One page at a time on narrow screens: the page's own proportions, and the
   book never taller than the viewport. */
:host([data-layout="single"]) { aspect-ratio: 5 / 8; }
:host(:focus-visible) .frame { box-shadow: 0 0 0 3px var(--ptb-accent); }
.frame { position: absolute; inset: 0; display: flex; flex-direction: column; border-radius: 6px;
  overflow: hidden; background: var(--ptb-background); }
/* Vertical swipes over the book scroll the document; a pinch zooms the book
   itself (drawn again at the zoom, so the text stays sharp); a drag from a page
   corner (the .corner zones over the canvas) is the book's. */
canvas { flex: 1; min-height: 0; width: 100%; display: block; touch-action: pan-y; cursor: grab; }
/* Zoomed in, a drag in any direction pans the book. */
:host([data-zoomed="true"]) canvas { touch-action: none; }
.corner { position: absolute; touch-action: none; cursor: grab; }
canvas.dragging { cursor: grabbing; }
.bar { display: flex; align-items: center; gap: 10px; padding: 6px 10px; background: var(--ptb-bar);
  border-top: 1px solid var(--ptb-rule); flex-wrap: wrap; }
.bar.rtl .nav { flex-direction: row-reverse; }
.nav { display: flex; align-items: center; gap: 8px; }
button, select, .goto { color: inherit; background: var(--ptb-control); border: 1px solid var(--ptb-border);
  border-radius: 4px; }
button { font: inherit; min-width: 2.4em; min-height: 2em; cursor: pointer; }
button:disabled { opacity: 0.4; cursor: default; }
button:focus-visible, select:focus-visible { outline: 3px solid var(--ptb-accent); outline-offset: 1px; }
button[aria-pressed="true"], button[aria-expanded="true"] { border-color: var(--ptb-accent); }
.pages { min-width: 9em; text-align: center; }
.goto { font: inherit; width: 6em; min-height: 2em; padding: 0 6px; }
.goto[aria-invalid="true"] { border-color: var(--ptb-warning); box-shadow: 0 0 0 1px var(--ptb-warning); }
.goto:focus-visible { outline: 3px solid var(--ptb-accent); outline-offset: 1px; }
.contents { font: inherit; min-height: 2em; max-width: 12em; }
/* The status shrinks (its whole text in its tooltip) rather than wrap the bar:
   a longer message must not resize the book under a drag. */
.status { margin-left: auto; font-size: 12px; color: var(--ptb-muted); min-width: 0; overflow: hidden;
  text-overflow: ellipsis; white-space: nowrap; flex: 1 1 8em; text-align: right; }
:host([data-layout="single"]) .bar { gap: 6px; padding: 4px 6px; }
:host([data-layout="single"]) .pages { min-width: 0; flex: 1; }
:host([data-layout="single"]) .nav { flex: 1 1 100%; }
:host([data-layout="single"]) .model-label { font-size: 0; }
:host([data-layout="single"]) .model-label select { font-size: 14px; }
:host([data-layout="single"]) .status { flex: 1; }
:host([data-layout="single"]) .goto { width: 4.5em; }
:host([data-layout="single"]) .contents { max-width: 8em; }
.status.offline { color: var(--ptb-warning); }
/* The page overview covers the book above the toolbar (its bottom set when it opens). */
.overview { position: absolute; left: 0; right: 0; top: 0; z-index: 2; overflow-y: auto;
  background: var(--ptb-bar); padding: 12px; box-sizing: border-box; }
.overview ul { list-style: none; margin: 0; padding: 0; display: grid; gap: 10px;
  grid-template-columns: repeat(auto-fill, minmax(84px, 1fr)); }
.overview button { display: flex; flex-direction: column; align-items: center; gap: 4px; width: 100%;
  padding: 4px; min-height: 0; }
.overview img { width: 100%; aspect-ratio: var(--ptb-page-aspect, 15 / 22); object-fit: contain;
  background: var(--ptb-background); }
.overview span { font-size: 12px; }
.sr-only { position: absolute; width: 1px; height: 1px; overflow: hidden; clip-path: inset(50%); white-space: nowrap; }
.overview button[aria-current="page"] { border-color: var(--ptb-accent); box-shadow: 0 0 0 2px var(--ptb-accent); }
.message { position: absolute; inset: 0 0 44px 0; display: none; align-items: center; justify-content: center;
  padding: 20px; text-align: center; color: var(--ptb-error); }
.message.shown { display: flex; }
`;

/** @p side of spread @p sp if it has a page there, else its other side. */
const framedSide = (sp, side) => (sp[side] ? side : side === 'left' ? 'right' : 'left');

/** The turn animation: the corner moves along this path, streamed as grabs. */
function pathPoint(a, b, t, lift) {
  const e = t < 0.5 ? 2 * t * t : 1 - 2 * (1 - t) * (1 - t); // ease in-out
  return { x: a.x + (b.x - a.x) * e, y: a.y + (b.y - a.y) * e + lift * Math.sin(Math.PI * e) };
}

export class PageTurnBook extends HTMLElement {
  /** No server reachable (or server="none"): the browser's peel2d turns the pages. */
  #offline = false;

  static get observedAttributes() {
    return ['manifest', 'images', 'server', 'model', 'url-sync', 'theme', 'page-size', 'paper'];
  }

  constructor() {
    super();
    const root = this.attachShadow({ mode: 'open' });
    root.innerHTML = `<style>${STYLE}</style>
      <div class="frame">
        <canvas part="canvas" aria-hidden="true"></canvas>
        <div class="sr-only shown-pages" role="group" aria-label="Pages shown"></div>
        <div class="corner" data-corner="0" hidden></div><div class="corner" data-corner="1" hidden></div>
        <div class="corner" data-corner="2" hidden></div><div class="corner" data-corner="3" hidden></div>
        <div class="message" role="alert"></div>
        <div class="overview" id="overview" role="dialog" aria-label="Pages" hidden><ul></ul></div>
        <div class="bar">
          <div class="nav">
            <button class="prev" type="button" aria-label="Previous page">&#8249;</button>
            <span class="pages" aria-live="polite" aria-atomic="true"></span>
            <button class="next" type="button" aria-label="Next page">&#8250;</button>
            <input class="goto" type="text" size="6" enterkeyhint="go" autocomplete="off"
              aria-label="Go to page: a number or a label" placeholder="Go to…">
          </div>
          <button class="overview-button" type="button" aria-label="Page overview" aria-expanded="false"
            aria-controls="overview" title="All pages"><svg width="14" height="14" viewBox="0 0 14 14" aria-hidden="true"
            fill="currentColor"><rect x="1" y="1" width="5" height="5"/><rect x="8" y="1" width="5" height="5"/><rect x="1" y="8" width="5" height="5"/><rect x="8" y="8" width="5" height="5"/></svg></button>
          <select class="contents" aria-label="Contents" hidden></select>
          <label class="model-label">Model <select class="model" aria-label="Page model"></select></label>
          <button class="fullscreen" type="button" aria-label="Full screen" aria-pressed="false" title="Full screen (f)"><svg width="14" height="14" viewBox="0 0 14 14" aria-hidden="true"
            fill="none" stroke="currentColor" stroke-width="1.8"><path d="M1 5V1h4M9 1h4v4M13 9v4H9M5 13H1V9"/></svg></button>
          <span class="status" role="status"></span>
        </div>
      </div>`;
    this.ui = {
      canvas: root.querySelector('canvas'), message: root.querySelector('.message'),
      bar: root.querySelector('.bar'), prev: root.querySelector('.prev'), next: root.querySelector('.next'),
      pages: root.querySelector('.pages'), model: root.querySelector('select.model'), status: root.querySelector('.status'),
      goto: root.querySelector('.goto'), corners: [...root.querySelectorAll('.corner')],
      contents: root.querySelector('.contents'), fullscreen: root.querySelector('.fullscreen'),
      overviewButton: root.querySelector('.overview-button'), overview: root.querySelector('.overview'),
      shownPages: root.querySelector('.shown-pages'),
    };
    this.overview = new OverviewPanel(this.ui.overview, (page) => {
      this.closeOverview();
      this.goTo(page);
    });
    // One page at a time (narrow or portrait screens): which page of the spread is framed.
    this.single = false;
    this.framed = 'right';
    this.zoomK = 1; // the view's zoom (1: the whole book or page); zoomAt: its centre
    this.book = null;
    this.spread = 0;
    this.sheet = { ...DEFAULT_PAGE };
    this.scene = null;
    this.store = null;
    this.connection = null;
    this.turn = null;
    this.queue = [];
    this.seq = 0;
    this.drawnSeq = null; // seq of the newest pose drawn
    this.grid = [16, 24];
    // Input is coalesced: a drag poses at most once per animation frame, with the
    // newest pointer (pendingMove), and not at all while the pointer rests.
    this.pendingMove = null;
    this.inputFrame = 0;
    this.trail = new MotionTrail(); // the drag's last moments, for a flick's release
    this.taps = new TapTracker();
    this.touches = new Map(); // touch pointers down: two make a pinch
    this.pinching = null;
    this.tapTimer = 0; // a touch tap's step, waiting out the double tap's window
    this.tapAction = null;
    const rates = { grabs: new RateMeter(), renders: new RateMeter() };
    this.rates = rates;
    this.stats = {
      grabsSent: 0, framesReceived: 0, framesDrawn: 0, framesDropped: 0, localPoses: 0, turns: 0, renders: 0,
      get grabsPerSecond() { return rates.grabs.perSecond(performance.now()); },
      get framesPerSecond() { return rates.renders.perSecond(performance.now()); },
    };
    this.connectionState = 'closed';
    this.#listen();
  }

  // Lifecycle ------------------------------------------------------------------

  connectedCallback() {
    if (!this.hasAttribute('tabindex')) this.tabIndex = 0;
    if (!this.hasAttribute('role')) this.setAttribute('role', 'region');
    if (!this.hasAttribute('aria-label')) this.setAttribute('aria-label', 'Book');
    if (!this.scene) {
      try {
        this.scene = new BookScene(this.ui.canvas, this.sheet);
      } catch (e) {
        this.#showMessage(`This browser cannot draw the book (WebGL: ${e.message}).`);
        return;
      }
    }
    this.darkQuery = globalThis.matchMedia?.('(prefers-color-scheme: dark)');
    this.onScheme = () => this.#applyTheme();
    this.darkQuery?.addEventListener?.('change', this.onScheme);
    this.#applyTheme();
    this.onHashChange = () => this.#followFragment();
    window.addEventListener('hashchange', this.onHashChange);
    // The host, and the canvas: the toolbar's height (a control shown, a wrap)
    // changes the canvas's without the host's.
    this.resizer = new ResizeObserver(() => this.#resize());
    this.resizer.observe(this);
    this.resizer.observe(this.ui.canvas);
    this.onVisibility = () => this.#showOnScreen();
    document.addEventListener('visibilitychange', this.onVisibility);
    this.viewer = globalThis.IntersectionObserver ? new IntersectionObserver((entries) => {
      this.intersecting = entries[entries.length - 1].isIntersecting;
      this.#showOnScreen();
    }) : null;
    this.viewer?.observe(this);
    this.#resize();
    // The hello names the book's page size, known once its manifest is read:
    // connecting before would ask the server for another page's tables. Till
    // then the menu holds the model asked for, as while connecting (or, with
    // server="none", the browser's own peel2d).
    this.#offline = (this.getAttribute('server') ?? '') === 'none';
    this.#fillMenu();
    this.#load().finally(() => {
      if (this.isConnected && !this.connection) this.#connect();
    });
  }

  disconnectedCallback() {
    window.removeEventListener('hashchange', this.onHashChange);
    this.darkQuery?.removeEventListener?.('change', this.onScheme);
    this.resizer?.disconnect();
    this.viewer?.disconnect();
    document.removeEventListener('visibilitychange', this.onVisibility);
    this.connection?.dispose();
    this.connection = null;
    cancelAnimationFrame(this.animFrame);
    cancelAnimationFrame(this.renderFrame);
    cancelAnimationFrame(this.inputFrame);
    cancelAnimationFrame(this.sizeCheck);
    clearTimeout(this.tapTimer);
    this.tapTimer = 0;
  }

  attributeChangedCallback(name, before, after) {
    if (before === after || !this.isConnected || !this.scene) return;
    if (name === 'manifest' || name === 'images' || name === 'page-size') this.#load();
    else if (name === 'server') this.#connect();
    else if (name === 'model') this.#switchModel(after);
    else if (name === 'theme') this.#applyTheme();
    else if (name === 'paper') this.#helloAgain();
  }

  /** Frees the GPU resources and the connection. */
  dispose() {
    this.disconnectedCallback();
    this.store?.dispose();
    this.overview.dispose();
    this.scene?.dispose();
    this.scene = null;
  }

  // Public API -----------------------------------------------------------------

  /** The model asked for (attribute `model`, default cone). */
  get model() {
    return this.getAttribute('model') || 'cone';
  }

  set model(name) {
    this.setAttribute('model', name);
  }

  get spreadCount() {
    return this.book ? this.book.spreads.length : 0;
  }

  /** Page indices (into book.pages) of the spread shown. */
  get pages() {
    return this.book ? [...this.book.spreads[this.spread].pages] : [];
  }

  /** Turns to the next spread (animated). */
  next() {
    this.#requestTurn(+1, 'api');
  }

  /** Turns to the previous spread (animated). */
  prev() {
    this.#requestTurn(-1, 'api');
  }

  /** Shows the spread holding page @p n (0-based index into book.pages), at once. */
  goTo(n) {
    if (!this.book) return;
    const index = Math.max(0, Math.min(this.book.pages.length - 1, Math.trunc(Number(n) || 0)));
    this.#abortTurn();
    this.queue = [];
    this.askedPage = index; // the URL names the page asked for, not its spread's first
    this.#setSpread(spreadOfPage(this.book.spreads, index));
  }

  /** The view's zoom: 1 is the whole book (or page); up to 8. */
  get zoom() {
    return this.zoomK;
  }

  /**
   * Zooms the view @p k times (1 to 8) towards @p at (a book point, metres;
   * default: where it looks now). Page images are asked for at the resolution
   * the zoomed view needs (IIIF Image API sizes where the manifest has them).
   */
  setZoom(k, at) {
    if (!this.scene || !this.book) return;
    const W = this.sheet.width;
    const H = this.sheet.height;
    const kk = Math.max(1, Math.min(8, Number(k) || 1));
    const base = this.zoomK > 1 ? this.zoomAt : this.scene.center;
    const c = at ?? base;
    this.zoomK = kk;
    this.zoomAt = kk > 1 ? { x: Math.max(-W, Math.min(W, c.x)), y: Math.max(0, Math.min(H, c.y)) } : base;
    this.scene.setZoom(kk, this.zoomAt.x, this.zoomAt.y);
    this.setAttribute('data-zoomed', String(kk > 1));
    this.#showOnScreen();
    this.#placeCorners();
    this.#requestTextures();
    this.#invalidate();
  }

  /** Zooms by @p factor about the client point (@p cx, @p cy): that book point stays under it. */
  #zoomBy(factor, cx, cy) {
    const from = this.zoomK;
    const to = Math.max(1, Math.min(8, from * factor));
    if (to === from) return;
    const p = cx !== undefined ? this.scene.pick(cx, cy) : null;
    const c = this.zoomK > 1 ? this.zoomAt : this.scene.center;
    let at = p ? { x: p.x + ((c.x - p.x) * from) / to, y: p.y + ((c.y - p.y) * from) / to } : c;
    this.setZoom(to, at);
    // The book is tilted to the view, so a zoom is not a uniform scaling of the
    // screen: a few corrections put the point back under the pointer.
    for (let k = 0; p && k < 3; ++k) {
      const q = this.scene.pick(cx, cy);
      if (!q) break;
      at = { x: this.zoomAt.x + p.x - q.x, y: this.zoomAt.y + p.y - q.y };
      this.setZoom(to, at);
    }
  }

  /** Shows every page as a thumbnail to jump to (the toolbar's overview button). */
  openOverview() {
    if (!this.book) return;
    this.ui.overview.style.bottom = `${this.ui.bar.offsetHeight}px`;
    this.ui.overviewButton.setAttribute('aria-expanded', 'true');
    this.overview.open(this.book, this.#visiblePages());
  }

  /** Hides the overview; the focus goes back to the book. */
  closeOverview() {
    if (!this.overview.isOpen) return;
    this.overview.close();
    this.ui.overviewButton.setAttribute('aria-expanded', 'false');
    this.focus({ preventScroll: true });
  }

  /** The book alone on the screen (the Fullscreen API), or back; a no-op where it is not offered. */
  async toggleFullscreen() {
    try {
      if (document.fullscreenElement === this) await document.exitFullscreen();
      else if (this.requestFullscreen && document.fullscreenEnabled !== false) await this.requestFullscreen();
      this.ui.fullscreen.setAttribute('aria-pressed', String(document.fullscreenElement === this));
    } catch (e) {
      this.#status(this.ui.status.dataset.state, `Full screen refused: ${e.message}`);
    }
  }

  /** Client (viewport) coordinates of a point of the book in book coordinates (metres). */
  clientPointOf(x, y) {
    const r = this.ui.canvas.getBoundingClientRect();
    const p = this.scene.project(x, y);
    return { x: r.left + p.x, y: r.top + p.y };
  }

  // Loading --------------------------------------------------------------------

  async #load() {
    const token = (this.loadToken = {});
    this.#showMessage('');
    let book;
    try {
      const images = this.getAttribute('images');
      const manifest = this.getAttribute('manifest');
      if (images && !manifest) {
        book = readImageList(images.split(/\s+/).filter(Boolean), { baseUrl: document.baseURI });
      } else if (manifest) {
        const res = await fetch(new URL(manifest, document.baseURI));
        if (!res.ok) throw new Error(`could not load the manifest ${manifest}: HTTP ${res.status}`);
        book = readBook(await res.text(), { baseUrl: res.url });
      } else {
        return;
      }
    } catch (e) {
      if (token !== this.loadToken) return;
      this.#showMessage(e.message);
      this.dispatchEvent(new CustomEvent('bookerror', { detail: { message: e.message } }));
      return;
    }
    if (token !== this.loadToken) return;
    this.store?.dispose();
    this.book = book;
    this.store = new TextureStore(book, () => this.#invalidate());
    this.sheet = this.#pageSize(book);
    this.scene.setSheet(this.sheet);
    this.closeOverview();
    this.style.setProperty('--ptb-page-aspect', `${this.sheet.width} / ${this.sheet.height}`);
    this.scene.setMirrored(book.direction === 'right-to-left');
    this.ui.bar.classList.toggle('rtl', book.direction === 'right-to-left');
    this.setAttribute('aria-label', `Book: ${book.title}`);
    this.#fillContents();
    this.#resize();
    this.#helloAgain();
    this.spread = -1;
    const asked = this.hasAttribute('url-sync') ? pageFromFragment(book, location.hash) : null;
    this.askedPage = asked ?? book.start;
    this.#setSpread(spreadOfPage(book.spreads, this.askedPage));
    this.dispatchEvent(new CustomEvent('bookload', { detail: { title: book.title, pages: book.pages.length, spreads: book.spreads.length } }));
  }

  /**
   * The page's physical size, metres, which the server's models bend: the
   * `page-size` attribute, else the manifest's IIIF Physical Dimensions, else
   * the default height in the first page's proportions. Where it came from is
   * pageSizeSource ('attribute', 'manifest', 'default').
   */
  #pageSize(book) {
    const attr = this.getAttribute('page-size');
    if (attr) {
      try {
        this.pageSizeSource = 'attribute';
        return parsePageSize(attr);
      } catch (e) {
        this.#showMessage(e.message);
      }
    }
    if (book.physical) {
      this.pageSizeSource = 'manifest';
      return { ...book.physical };
    }
    this.pageSizeSource = 'default';
    const first = book.pages.find((p) => p.width && p.height && !p.facing);
    const aspect = first ? first.width / first.height : DEFAULT_PAGE.width / DEFAULT_PAGE.height;
    return { width: +(DEFAULT_PAGE.height * Math.min(2, Math.max(0.3, aspect))).toFixed(4), height: DEFAULT_PAGE.height };
  }

  #showMessage(text) {
    this.ui.message.textContent = text;
    this.ui.message.classList.toggle('shown', !!text);
  }

  // Server ---------------------------------------------------------------------

  #connect() {
    this.connection?.dispose();
    this.connection = null;
    const server = this.getAttribute('server') ?? '';
    this.#offline = server === 'none';
    this.serverModel = null;
    this.#fillMenu();
    if (server === 'none') {
      this.#status('offline', 'Offline: pages turn with the built-in peel2d');
      return;
    }
    const c = new Connection(serverUrl(server), () => ({
      model: this.model, page: this.sheet, grid: this.grid, paper: this.#paper(),
    }));
    this.connection = c;
    c.addEventListener('state', (ev) => {
      const { state, retryIn, reason } = ev.detail;
      if (state === 'offline') {
        // The retry's countdown goes to the tooltip: the live region announces
        // the change to offline once, not every retry.
        this.#status('offline', `Server ${(reason ?? 'unreachable').replace(/^server /i, '')}: pages turn with the built-in peel2d; retrying`,
          `Next try in ${(retryIn / 1000).toFixed(1)} s`);
      } else if (state === 'connecting') {
        this.#status('connecting', 'Connecting to the page server…');
      }
      this.connectionState = state;
      if (state === 'offline') this.#offline = true;
      if (state !== 'ready') this.#fillMenu(); // on ready: the ready listener fills it
      this.dispatchEvent(new CustomEvent('connection', { detail: { state } }));
    });
    c.addEventListener('ready', (ev) => {
      const r = ev.detail;
      c.fellBack = false;
      this.#offline = false;
      if (Array.isArray(r.grid)) this.grid = r.grid;
      this.serverModel = r.model;
      this.#fillMenu();
      if (r.stand_in) {
        this.preparing = { model: r.model, standIn: r.stand_in };
        this.#statusPreparing(r.preparing?.done ?? 0, r.preparing?.total ?? 0);
      } else {
        this.preparing = null;
        this.#status('ready', `Live: ${r.model} (${r.source ?? 'live'}), grid ${this.grid.join('×')}`);
      }
    });
    c.addEventListener('progress', (ev) => {
      if (this.preparing && ev.detail.model === this.preparing.model) this.#statusPreparing(ev.detail.done, ev.detail.total);
    });
    c.addEventListener('frame', (ev) => this.#onFrame(ev.detail));
    c.addEventListener('error', (ev) => {
      const e = ev.detail;
      this.#status(this.connectionState, `Server: ${e.message ?? e.code}`);
      if (!c.ready && ['unknown_model', 'not_cached', 'unknown_paper'].includes(e.code) && !c.fellBack) {
        // The hello was refused for its model or paper: ask for the protocol's
        // defaults instead, so that the book is still served live.
        c.fellBack = true;
        c.sendHello({ model: 'cone', paper: 'office80' });
        return;
      }
      if (['unknown_model', 'not_cached', 'out_of_range'].includes(e.code) && this.serverModel) {
        this.ui.model.value = this.serverModel;
      }
    });
    c.connect();
  }

  /**
   * The server computes the physical model's table for this page (a page size
   * or paper it had none for) and turns the pages with a live model meanwhile.
   */
  #statusPreparing(done, total) {
    const { model, standIn } = this.preparing;
    const pct = total > 0 ? Math.floor((100 * done) / total) : 0;
    // The live region says it in quarters, not at every message (about one a second).
    const step = 25 * Math.floor(pct / 25);
    this.#status('ready', `Preparing ${model}: ${step}%`,
      `${pct}% done: the page server computes how this page bends under ${model}; until then it turns with ${standIn}`);
  }

  #status(state, text, detail = '') {
    // Unchanged text is not written again, so a screen reader does not repeat it.
    if (this.ui.status.textContent !== text) this.ui.status.textContent = text;
    this.ui.status.title = detail ? `${text} (${detail})` : text;
    this.ui.status.classList.toggle('offline', state === 'offline');
    this.ui.status.dataset.state = state;
  }

  /**
   * The model menu offers only what a server has named. Connected: the last
   * ready's `models` (and its `model`, the one in force). Otherwise the one model
   * in use, disabled: before the first ready the model asked for ("connecting");
   * with no server reachable, or server="none", the browser's own peel2d, which is
   * then what turns the pages.
   */
  #fillMenu() {
    const sel = this.ui.model;
    const ready = this.connection?.live ? this.connection.ready : null;
    let options;
    let value;
    if (ready) {
      const models = (Array.isArray(ready.models) ? ready.models : []).filter((m) => typeof m === 'string' && m);
      if (typeof ready.model === 'string' && ready.model && !models.includes(ready.model)) models.push(ready.model);
      options = models.map((m) => new Option(m, m));
      value = ready.model;
      sel.title = 'The models this page server serves';
    } else if (this.#offline) {
      options = [new Option('peel2d (in this browser)', 'peel2d')];
      value = 'peel2d';
      sel.title = 'No page server: the browser turns the pages itself (peel2d)';
    } else {
      options = [new Option(`${this.model} (connecting…)`, this.model)];
      value = this.model;
      sel.title = 'The models are listed once the page server answers';
    }
    sel.replaceChildren(...options);
    sel.value = value;
    sel.disabled = !ready || options.length < 2;
  }

  #switchModel(name) {
    if (!name) return;
    if (!this.connection?.live) {
      this.#fillMenu();
      return;
    }
    // Shown at once if the server named it; the server answers ready or error.
    if ([...this.ui.model.options].some((o) => o.value === name)) this.ui.model.value = name;
    this.connection.model({ model: name, page: this.sheet, grid: this.grid, paper: this.#paper() });
  }

  /** Sends the page size and grid again (after a new book or a resize). */
  #helloAgain() {
    // The model in force (after a refused hello it may differ from the attribute).
    const model = this.connection?.ready?.model ?? this.model;
    if (this.connection?.live) this.connection.model({ model, page: this.sheet, grid: this.grid, paper: this.#paper() });
  }

  /** The paper stock asked for (attribute `paper`, default office80). */
  #paper() {
    return this.getAttribute('paper') || 'office80';
  }

  // Layout ---------------------------------------------------------------------

  #resize() {
    if (!this.scene) return;
    const hostWidth = this.getBoundingClientRect().width;
    const portrait = globalThis.matchMedia?.('(orientation: portrait)').matches ?? false;
    const single = hostWidth < SINGLE_BELOW_PX || (portrait && hostWidth < SINGLE_PORTRAIT_PX);
    if (single !== this.single || !this.hasAttribute('data-layout')) {
      this.single = single;
      this.setAttribute('data-layout', single ? 'single' : 'spread');
      if (this.book) this.#setFocus(this.#sideOf(this.#visiblePages()[0]), false);
    }
    const r = this.ui.canvas.getBoundingClientRect();
    this.scene.setSize(r.width, r.height, Math.min(2, window.devicePixelRatio || 1));
    // Called in the middle of a change (a book loaded, its controls shown) the
    // layout read may be one that does not last, and a size that changes back
    // within the frame is no change to the ResizeObserver: look again once the
    // frame is laid out.
    cancelAnimationFrame(this.sizeCheck);
    this.sizeCheck = requestAnimationFrame(() => {
      const now = this.ui.canvas.getBoundingClientRect();
      const size = this.scene?.size;
      if (size && (Math.abs(now.width - size.width) > 0.5 || Math.abs(now.height - size.height) > 0.5)) this.#resize();
    });
    this.#applyView(false);
    // Parked (off screen, or a hidden tab) or zoomed in, the grid stays the small one.
    if (!this.parked && this.zoomK === 1) {
      const [nx, ny] = this.#fitGrid();
      const changed = Math.abs(nx - this.grid[0]) > 0.25 * this.grid[0];
      if (changed || !this.gridChosen) {
        this.grid = [nx, ny];
        this.gridChosen = true;
        if (changed) this.#helloAgain();
      }
    }
    this.#requestTextures();
    this.#invalidate();
  }

  /**
   * The grid resolution that fits the page's size on screen: a vertex every
   * ~12 CSS pixels of page width, the rows in the page's proportion.
   */
  #fitGrid() {
    const px = this.scene.pagePixels();
    const max = this.connection?.ready?.limits?.max_grid ?? [128, 128];
    const nx = Math.max(4, Math.min(max[0], Math.round(px.width / 12)));
    const ny = Math.max(4, Math.min(max[1], Math.round((nx * this.sheet.height) / this.sheet.width)));
    return [nx, ny];
  }

  /**
   * Off screen (IntersectionObserver) or in a hidden tab, nothing is drawn
   * and the server is asked for the smallest grid, so that a reader's other
   * tabs hold no more of its memory than they need; zoomed in, the smallest
   * grid too (no page turns then); on screen and unzoomed again, the grid that
   * fits the page.
   */
  #showOnScreen() {
    if (!this.scene) return;
    const parked = document.hidden || this.intersecting === false;
    // Zoomed in, no page turns (a turn zooms out first): the grid is not used either.
    const small = parked || this.zoomK > 1;
    if (parked !== !!this.parked) {
      this.parked = parked;
      this.setAttribute('data-parked', String(parked));
      if (!parked) this.#invalidate();
    }
    const grid = small ? PARKED_GRID : this.#fitGrid();
    if (grid[0] !== this.grid[0] || grid[1] !== this.grid[1]) {
      this.grid = grid;
      this.#helloAgain();
    }
  }

  #requestTextures() {
    if (!this.book || !this.store) return;
    const px = this.scene.pagePixels().width * Math.min(2, window.devicePixelRatio || 1);
    const keep = new Set();
    // The current spread first, then its neighbours.
    for (const d of [0, 1, -1, 2, -2]) {
      const s = this.book.spreads[this.spread + d];
      if (!s) continue;
      for (const p of s.pages) {
        keep.add(p);
        this.store.request(p, px);
      }
    }
    for (const d of [3, -3]) for (const p of this.book.spreads[this.spread + d]?.pages ?? []) keep.add(p);
    this.store.trim(keep);
  }

  #face(slot) {
    return slot ? { texture: this.store.texture(slot.page), slot } : null;
  }

  /** Static pages, stacks and buttons for the spread (and the turn under way). */
  #layout() {
    if (!this.book || !this.scene) return;
    const spreads = this.book.spreads;
    const s = spreads[this.spread];
    let left = s.left;
    let right = s.right;
    const t = this.turn;
    if (t && t.drawn) {
      if (t.dir > 0) right = spreads[this.spread + 1].right;
      else left = spreads[this.spread - 1].left;
    }
    // A side with no page is the inside of a cover only at the book's ends;
    // within the book (a page alone before a fold-out) it is blank paper.
    const leftFrom = t && t.drawn && t.dir < 0 ? this.spread - 1 : this.spread;
    const rightFrom = t && t.drawn && t.dir > 0 ? this.spread + 1 : this.spread;
    const blank = { texture: null, slot: { u0: 0, u1: 1 } };
    const leftFace = left ? this.#face(left) : leftFrom > 0 ? blank : null;
    const rightFace = right ? this.#face(right) : rightFrom < spreads.length - 1 ? blank : null;
    this.scene.setStatic(leftFace, rightFace);
    this.scene.setStacks(this.spread, spreads.length - 1 - this.spread);
    // One page at a time, the other page of the spread is a step too.
    const pan = (side) => this.single && this.framed !== side && !!s[side];
    this.ui.prev.disabled = this.spread <= 0 && !pan('left');
    this.ui.next.disabled = this.spread >= spreads.length - 1 && !pan('right');
    this.#placeCorners();
    this.#invalidate();
  }

  /** The side ('left' or 'right') of page @p k in the spread shown; a fold-out's first half is its left. */
  #sideOf(k) {
    const sp = this.book?.spreads[this.spread];
    if (!sp) return 'right';
    if (sp.left && sp.left.page === k) return 'left';
    if (sp.right && sp.right.page === k) return 'right';
    return sp.right ? 'right' : 'left';
  }

  /** The pages on screen: the spread's, or the framed one. */
  #visiblePages() {
    const sp = this.book?.spreads[this.spread];
    if (!sp) return [];
    if (!this.single) return [...sp.pages];
    const slot = sp[this.framed] ?? sp.right ?? sp.left;
    return [slot.page];
  }

  /** One page at a time: frames the @p side page of the spread (the other if it has none). */
  #setFocus(side, animate) {
    const sp = this.book?.spreads[this.spread];
    if (!sp) return;
    side = framedSide(sp, side);
    const changed = side !== this.framed;
    this.framed = side;
    this.#applyView(animate);
    this.#showWhere();
    this.#layout();
    if (changed && this.single) {
      this.lastShown = this.#visiblePages().join();
      this.dispatchEvent(new CustomEvent('pagechange', { detail: this.#pageDetail() }));
    }
  }

  /** Points the camera at the open book, or at the framed page (panned when @p animate). */
  #applyView(animate) {
    if (!this.scene) return;
    if (this.zoomK > 1) {
      this.zoomK = 1;
      this.scene.setZoom(1, 0, 0);
      this.setAttribute('data-zoomed', 'false');
      this.#showOnScreen();
    }
    const W = this.sheet.width;
    const to = this.single ? { x: this.framed === 'left' ? -W / 2 : W / 2, pages: 1 } : { x: 0, pages: 2 };
    cancelAnimationFrame(this.viewFrame);
    this.viewFrame = 0;
    const from = { ...this.scene.view };
    const reduced = globalThis.matchMedia?.('(prefers-reduced-motion: reduce)').matches;
    if (!animate || reduced || (from.x === to.x && from.pages === to.pages)) {
      this.scene.setView(to.x, to.pages);
      this.#placeCorners();
      this.#invalidate();
      return;
    }
    for (const z of this.ui.corners) z.hidden = true;
    const start = performance.now();
    const step = () => {
      const k = Math.min(1, (performance.now() - start) / 260);
      const e = k < 0.5 ? 2 * k * k : 1 - 2 * (1 - k) * (1 - k);
      this.scene.setView(from.x + (to.x - from.x) * e, from.pages + (to.pages - from.pages) * e);
      this.#invalidate();
      if (k < 1) {
        this.viewFrame = requestAnimationFrame(step);
      } else {
        this.viewFrame = 0;
        this.#placeCorners();
      }
    };
    this.viewFrame = requestAnimationFrame(step);
  }

  /**
   * The corner zones: where a touch starts a drag of the page instead of
   * scrolling the document (touch-action: none over them only). The outer
   * corners of each page that can turn, on screen.
   */
  #placeCorners() {
    const zones = this.ui.corners;
    if (!this.scene || !this.book || this.viewFrame || this.zoomK > 1) {
      for (const z of zones) z.hidden = true;
      return;
    }
    const W = this.sheet.width;
    const H = this.sheet.height;
    const sides = [];
    if (this.#canTurn(+1) && (!this.single || this.framed === 'right')) sides.push(+1);
    if (this.#canTurn(-1) && (!this.single || this.framed === 'left')) sides.push(-1);
    const c = this.ui.canvas;
    const s = 0.3 * W;
    let k = 0;
    for (const side of sides) {
      for (const top of [false, true]) {
        const x0 = side * (W - s);
        const x1 = side * (W + 0.04 * W);
        const y0 = top ? H - s : -0.04 * H;
        const y1 = top ? H + 0.04 * H : s;
        const pts = [[x0, y0], [x1, y0], [x0, y1], [x1, y1]].map(([x, y]) => this.scene.project(x, y));
        const left = Math.max(0, Math.min(...pts.map((p) => p.x)));
        const topPx = Math.max(0, Math.min(...pts.map((p) => p.y)));
        const right = Math.min(c.clientWidth, Math.max(...pts.map((p) => p.x)));
        const bottom = Math.min(c.clientHeight, Math.max(...pts.map((p) => p.y)));
        const z = zones[k++];
        z.hidden = !(right > left && bottom > topPx);
        Object.assign(z.style, { left: `${c.offsetLeft + left}px`, top: `${c.offsetTop + topPx}px`,
          width: `${right - left}px`, height: `${bottom - topPx}px` });
      }
    }
    for (; k < zones.length; ++k) zones[k].hidden = true;
  }

  #pageDetail() {
    const sp = this.book.spreads[this.spread];
    const labels = sp.pages.map((p) => this.book.pages[p].label);
    return { spread: this.spread, pages: [...sp.pages], labels, visible: this.#visiblePages() };
  }

  /** The toolbar's count and the URL for the pages on screen. */
  #showWhere() {
    if (!this.book) return;
    const visible = { pages: this.#visiblePages() };
    this.ui.pages.textContent = pageCountText(this.book, visible);
    // The pages drawn in the canvas, named for screen readers: the page's
    // number and label, and its summary where the manifest gives one.
    this.ui.shownPages.replaceChildren(...visible.pages.map((k) => {
      const p = this.book.pages[k];
      const e = document.createElement('div');
      e.setAttribute('role', 'img');
      const label = p.label && p.label !== String(k + 1) ? ` (${p.label})` : '';
      e.setAttribute('aria-label', `Page ${k + 1}${label}${p.summary ? `: ${p.summary}` : ''}`);
      return e;
    }));
    this.#writeFragment(visible);
  }

  /**
   * Shows spread @p index. One page at a time, @p focus says which of its
   * pages is framed (default: the page asked for by goTo, else the right),
   * panned to with @p animate.
   */
  #setSpread(index, { focus, animate = false } = {}) {
    const before = this.spread;
    this.spread = Math.max(0, Math.min(this.book.spreads.length - 1, index));
    const sp = this.book.spreads[this.spread];
    let side = focus;
    if (!side) side = this.#sideOf(sp.pages.includes(this.askedPage) ? this.askedPage : -1);
    this.framed = framedSide(sp, side);
    this.#applyView(animate);
    this.#layout();
    this.#requestTextures();
    const shown = this.#visiblePages().join();
    this.#showWhere();
    if (before !== this.spread || shown !== this.lastShown) {
      this.dispatchEvent(new CustomEvent('pagechange', { detail: this.#pageDetail() }));
    }
    this.lastShown = shown;
  }

  #invalidate() {
    if (this.renderFrame || !this.scene || this.parked) return;
    this.renderFrame = requestAnimationFrame(() => {
      this.renderFrame = 0;
      if (!this.scene) return;
      this.scene.render();
      ++this.stats.renders;
      this.rates.renders.tick(performance.now());
    });
  }

  /** The 3D scene's background follows the theme's --ptb-background. */
  #applyTheme() {
    if (!this.scene) return;
    const css = getComputedStyle(this).getPropertyValue('--ptb-background').trim();
    if (css) this.scene.setBackground(css);
    this.#invalidate();
  }

  // Navigation -----------------------------------------------------------------

  /** The table of contents (IIIF ranges) as a menu; hidden for a book without one. */
  #fillContents() {
    const sel = this.ui.contents;
    const entries = this.book?.contents ?? [];
    const options = [new Option('Contents…', '', true, true)];
    options[0].disabled = true;
    for (const e of entries) options.push(new Option(`${'\u2003'.repeat(Math.min(4, e.depth))}${e.label}`, String(e.page)));
    sel.replaceChildren(...options);
    sel.hidden = entries.length === 0;
  }

  /** The page box: a label or a number; a page the book does not have is marked invalid. */
  #goToTyped() {
    const box = this.ui.goto;
    if (!this.book || !box.value.trim()) return;
    const k = findPage(this.book, box.value);
    if (k === null) {
      box.setAttribute('aria-invalid', 'true');
      this.#status(this.ui.status.dataset.state, `No page “${box.value.trim()}” in this book`);
      return;
    }
    box.removeAttribute('aria-invalid');
    box.value = '';
    this.goTo(k);
  }

  /** With url-sync: the URL names a page on screen (kept if it already does). */
  #writeFragment(spread) {
    if (!this.hasAttribute('url-sync') || !this.book) return;
    const named = pageFromFragment(this.book, location.hash);
    if (named !== null && spread.pages.includes(named)) return;
    const page = spread.pages.includes(this.askedPage) ? this.askedPage : spread.pages[0];
    const hash = fragmentWithPage(this.book, location.hash, page);
    history.replaceState(history.state, '', hash);
  }

  /** With url-sync: a fragment changed by the reader (typed, or a link) shows its page. */
  #followFragment() {
    if (!this.hasAttribute('url-sync') || !this.book) return;
    const k = pageFromFragment(this.book, location.hash);
    if (k !== null && !this.#visiblePages().includes(k)) this.goTo(k);
  }

  // Turning --------------------------------------------------------------------

  #canTurn(dir) {
    if (!this.book) return false;
    const to = this.spread + dir;
    return to >= 0 && to < this.book.spreads.length;
  }

  #beginTurn(dir, corner, source) {
    const sp = this.book.spreads;
    const faces = dir > 0
      ? { front: this.#face(sp[this.spread].right), back: this.#face(sp[this.spread + 1].left) }
      : { front: this.#face(sp[this.spread].left), back: this.#face(sp[this.spread - 1].right) };
    const W = this.sheet.width;
    const H = this.sheet.height;
    this.turn = { dir, corner, source, faces: { ...faces, backward: dir < 0 }, drawn: false,
      pointer: { x: W, y: corner === 'top' ? H : 0 }, offset: { x: 0, y: 0 },
      // What the model's drawn corner misses the cursor by, learned from the
      // frames (aim): added to every pointer of the drag.
      bias: { x: 0, y: 0 }, corrections: 0 };
    ++this.stats.turns;
    this.dispatchEvent(new CustomEvent('turnstart', { detail: { direction: dir > 0 ? 'forward' : 'backward', source } }));
  }

  /** Poses the leaf for a pointer in the turn's model frame: a grab, or local peel2d. */
  #poseAt(p) {
    const t = this.turn;
    t.pointer = p;
    const seq = (this.seq = nextSeq(this.seq));
    if (this.connection?.live && this.connection.grab(seq, p.x, p.y, t.corner)) {
      ++this.stats.grabsSent;
      this.rates.grabs.tick(performance.now());
      t.lastSeq = seq;
      return;
    }
    ++this.stats.localPoses;
    this.#draw(peel2dFrame(this.sheet, { x: p.x, y: p.y, corner: t.corner }, seq));
  }

  #onFrame(frame) {
    ++this.stats.framesReceived;
    if (!this.turn) return; // a late answer to a turn that has ended
    // Latest wins: never draw a frame older than the newest drawn.
    if (!isNewerSeq(frame.seq, this.drawnSeq)) {
      ++this.stats.framesDropped;
      return;
    }
    if (frame.kind === 'profile') {
      frame = { ...frame, kind: 'grid', positions: expandProfile(frame, this.sheet.height) };
    }
    this.#draw(frame);
  }

  #draw(pose) {
    const t = this.turn;
    if (!t) return;
    if (isNewerSeq(pose.seq, this.drawnSeq)) this.drawnSeq = pose.seq;
    if (!pose.local) ++this.stats.framesDrawn;
    t.faces.front = t.faces.front && this.#face(t.faces.front.slot);
    t.faces.back = t.faces.back && this.#face(t.faces.back.slot);
    this.scene.showTurn(pose, t.faces);
    this.lastPoseKind = pose.kind;
    if (!t.drawn) {
      t.drawn = true;
      this.#layout();
    }
    this.#invalidate();
    if (pose.kind === 'grid' && pose.seq === t.lastSeq) this.#correctAim(pose);
  }

  /**
   * The geometric models do not all put the corner on its target (the
   * cylinder keeps the corner on its edge line, the cone on its own cone), so
   * the aim is closed over the frames: where the drawn corner misses the
   * cursor's ray at the corner's own height, the drag's bias moves the next
   * pointer by the miss, a few frames while the cursor rests, until the corner
   * is within 0.2 % of W or the model cannot get nearer.
   */
  #correctAim(pose) {
    const t = this.turn;
    if (!t || t.animating || t.source !== 'drag' || !t.aimed || !this.cursor || t.corrections >= 6) return;
    const { nx, ny } = pose;
    const k = 3 * ((t.corner === 'top' ? ny - 1 : 0) * nx + nx - 1);
    const v = pose.positions;
    if (!v || k + 2 >= v.length) return;
    const hit = this.scene.pickAt(this.cursor.x, this.cursor.y, v[k + 2]);
    if (!hit) return;
    const W = this.sheet.width;
    const ex = (t.dir > 0 ? hit.x : -hit.x) + t.offset.x - v[k];
    const ey = hit.y + t.offset.y - v[k + 1];
    if (Math.hypot(ex, ey) < 0.002 * W) return;
    ++t.corrections;
    const b = { x: t.bias.x + 0.8 * ex, y: t.bias.y + 0.8 * ey };
    const m = Math.hypot(b.x, b.y);
    const cap = 0.5 * W; // the bias never takes the pointer far from the cursor
    t.bias = m > cap ? { x: (b.x * cap) / m, y: (b.y * cap) / m } : b;
    this.pendingMove = { x: t.aimed.x + t.bias.x, y: t.aimed.y + t.bias.y };
    if (!this.inputFrame) this.inputFrame = requestAnimationFrame(() => this.#flushMove());
  }

  /** Animates the corner from where it is to the end (complete) or back (fall back). */
  #animate(complete, speed = 1) {
    const t = this.turn;
    const W = this.sheet.width;
    const H = this.sheet.height;
    const y0 = t.corner === 'top' ? H : 0;
    const from = { ...t.pointer };
    const to = { x: complete ? -W : W, y: y0 };
    const span = Math.abs(to.x - from.x) / (2 * W);
    // Readers who ask for less motion get a quick turn.
    const reduced = globalThis.matchMedia?.('(prefers-reduced-motion: reduce)').matches;
    const duration = (180 + 520 * span) / speed / (reduced ? 4 : 1);
    const lift = (t.corner === 'top' ? -1 : 1) * (complete ? 0.12 : 0.04) * H * span;
    t.animating = true;
    const start = performance.now();
    const step = () => {
      if (this.turn !== t) return;
      const k = Math.min(1, (performance.now() - start) / duration);
      this.#poseAt(pathPoint(from, to, k, lift));
      if (k < 1) this.animFrame = requestAnimationFrame(step);
      else this.#endTurn(complete);
    };
    this.animFrame = requestAnimationFrame(step);
  }

  #endTurn(complete) {
    const t = this.turn;
    if (!t) return;
    if (this.connection?.live) this.connection.release((this.seq = nextSeq(this.seq)));
    this.turn = null;
    this.scene.clearTurn();
    this.ui.canvas.classList.remove('dragging');
    // One page at a time, a completed turn frames the back of the leaf just turned.
    if (complete) this.#setSpread(this.spread + t.dir, { focus: t.dir > 0 ? 'left' : 'right', animate: true });
    else this.#layout();
    this.dispatchEvent(new CustomEvent('turnend', { detail: { direction: t.dir > 0 ? 'forward' : 'backward', completed: complete } }));
    const nextDir = this.queue.shift();
    if (nextDir) this.#requestTurn(nextDir, 'api');
  }

  #abortTurn() {
    if (!this.turn) return;
    cancelAnimationFrame(this.animFrame);
    this.turn = null;
    this.scene.clearTurn();
    this.#layout();
  }

  #requestTurn(dir, source) {
    if (!this.book) return;
    if (this.zoomK > 1) this.setZoom(1); // a turn shows the whole page again
    if (this.turn) {
      if (this.queue.length < 4) this.queue.push(dir);
      return;
    }
    // One page at a time: the spread's other page comes first, by a pan.
    const sp = this.book.spreads[this.spread];
    const other = dir > 0 ? 'right' : 'left';
    if (this.single && this.framed !== other && sp[other]) {
      this.#setFocus(other, true);
      return;
    }
    if (!this.#canTurn(dir)) return;
    this.#beginTurn(dir, 'bottom', source);
    this.#poseAt({ ...this.turn.pointer });
    this.#animate(true);
  }

  // Input ----------------------------------------------------------------------

  /** The book point under a pointer event, in the book's own frame. */
  #bookPoint(ev) {
    return this.scene?.pick(ev.clientX, ev.clientY) ?? null;
  }

  #listen() {
    const { canvas } = this.ui;
    canvas.addEventListener('pointerdown', (ev) => this.#pointerDown(ev));
    canvas.addEventListener('pointermove', (ev) => this.#pointerMove(ev));
    canvas.addEventListener('pointerup', (ev) => this.#pointerUp(ev, false));
    canvas.addEventListener('pointercancel', (ev) => this.#pointerUp(ev, true));
    // Ctrl + wheel (and a trackpad's pinch, which browsers send as one) zooms
    // about the pointer; a plain wheel scrolls the document as ever.
    canvas.addEventListener('wheel', (ev) => {
      if (!ev.ctrlKey || !this.book) return;
      ev.preventDefault();
      this.#zoomBy(Math.exp(-ev.deltaY * 0.01), ev.clientX, ev.clientY);
    }, { passive: false });
    for (const z of this.ui.corners) {
      z.addEventListener('pointerdown', (ev) => this.#pointerDown(ev));
      z.addEventListener('pointermove', (ev) => this.#pointerMove(ev));
      z.addEventListener('pointerup', (ev) => this.#pointerUp(ev, false));
      z.addEventListener('pointercancel', (ev) => this.#pointerUp(ev, true));
    }
    this.ui.prev.addEventListener('click', () => this.prev());
    this.ui.overviewButton.addEventListener('click', () => {
      if (this.overview.isOpen) this.closeOverview();
      else this.openOverview();
    });
    this.ui.fullscreen.addEventListener('click', () => this.toggleFullscreen());
    this.addEventListener('fullscreenchange', () => {
      this.ui.fullscreen.setAttribute('aria-pressed', String(document.fullscreenElement === this));
    });
    this.ui.next.addEventListener('click', () => this.next());
    this.ui.model.addEventListener('change', () => this.setAttribute('model', this.ui.model.value));
    this.ui.goto.addEventListener('keydown', (ev) => {
      if (ev.key === 'Enter') this.#goToTyped();
    });
    this.ui.goto.addEventListener('change', () => this.#goToTyped());
    this.ui.contents.addEventListener('change', () => {
      const k = Number(this.ui.contents.value);
      this.ui.contents.selectedIndex = 0;
      if (Number.isInteger(k) && k >= 0) this.goTo(k);
    });
    this.ui.goto.addEventListener('input', () => this.ui.goto.removeAttribute('aria-invalid'));
    this.addEventListener('keydown', (ev) => this.#key(ev));
  }

  /**
   * Two fingers on the book: a pinch zooms it about their midpoint (up to 8×)
   * and moving them together pans, the book point first under the midpoint
   * kept under it; never a turn. @return true when the event was the pinch's.
   */
  #pinch(ev, phase) {
    if (ev.pointerType !== 'touch' || !this.book) return false;
    const t = this.touches;
    if (phase === 'down') t.set(ev.pointerId, { x: ev.clientX, y: ev.clientY });
    else if (phase === 'up') t.delete(ev.pointerId);
    else if (t.has(ev.pointerId)) t.set(ev.pointerId, { x: ev.clientX, y: ev.clientY });
    if (t.size < 2) {
      const was = !!this.pinching;
      this.pinching = null;
      return was && phase !== 'down';
    }
    const [a, b] = [...t.values()];
    const mid = { x: (a.x + b.x) / 2, y: (a.y + b.y) / 2 };
    const d = Math.max(1, Math.hypot(a.x - b.x, a.y - b.y));
    if (!this.pinching) {
      if (this.turn && !this.turn.animating) return false; // a drag under way keeps going
      this.press = null;
      this.taps.forget();
      this.pinching = { d0: d, k0: this.zoomK, at: this.scene.pick(mid.x, mid.y) };
      ev.preventDefault?.();
      return true;
    }
    ev.preventDefault?.();
    const p = this.pinching;
    const k = Math.max(1, Math.min(8, (p.k0 * d) / p.d0));
    if (k !== this.zoomK) this.#zoomBy(k / this.zoomK, mid.x, mid.y);
    const q = this.zoomK > 1 && p.at ? this.scene.pick(mid.x, mid.y) : null;
    if (q) this.setZoom(this.zoomK, { x: this.zoomAt.x + p.at.x - q.x, y: this.zoomAt.y + p.at.y - q.y });
    return true;
  }

  #pointerDown(ev) {
    if (this.#pinch(ev, 'down')) return;
    if (!this.book || (ev.button !== undefined && ev.button > 0)) return;
    if (this.press && this.press.id !== ev.pointerId) {
      // A second finger: a pinch, not a turn (a drag under way keeps going).
      if (!this.press.moved) this.press = null;
      return;
    }
    if (this.zoomK > 1 && !this.turn) {
      // Zoomed in, a drag moves the view: a gesture is a pan or a turn, never both.
      ev.preventDefault();
      try {
        this.ui.canvas.setPointerCapture(ev.pointerId);
      } catch { /* synthetic events have no capture */ }
      this.press = { id: ev.pointerId, x: ev.clientX, y: ev.clientY, x0: ev.clientX, y0: ev.clientY, pan: true, moved: false };
      return;
    }
    const p = this.#bookPoint(ev);
    if (!p) return;
    const W = this.sheet.width;
    const H = this.sheet.height;
    if (p.y < -0.05 * H || p.y > 1.05 * H || Math.abs(p.x) > 1.08 * W) return;
    const dir = p.x >= 0 ? +1 : -1;
    if (this.turn) {
      // A click during a turn queues its turn, as a key does; no drag starts.
      if (Math.abs(p.x) >= 0.5 * W) {
        ev.preventDefault();
        this.press = { id: ev.pointerId, x: ev.clientX, y: ev.clientY, book: p, dir, moved: false, queued: true };
      }
      return;
    }
    // Only the outer half of a page can be grabbed (one page at a time: of the
    // page framed); the corner nearest the pointer is held. Elsewhere a tap
    // steps (one page at a time) and a swipe is the browser's (it scrolls).
    const onFramed = !this.single || (this.framed === 'right') === (dir > 0);
    if (Math.abs(p.x) < 0.5 * W || !onFramed || !this.#canTurn(dir)) {
      this.press = { id: ev.pointerId, x: ev.clientX, y: ev.clientY, book: p, dir, moved: false, tapOnly: true };
      return;
    }
    ev.preventDefault();
    this.focus({ preventScroll: true });
    try {
      this.ui.canvas.setPointerCapture(ev.pointerId);
    } catch { /* synthetic events have no capture */ }
    this.press = { id: ev.pointerId, x: ev.clientX, y: ev.clientY, book: p, dir, moved: false,
      corner: p.y < H / 2 ? 'bottom' : 'top' };
  }

  #pointerMove(ev) {
    if (this.#pinch(ev, 'move')) return;
    const pr = this.press;
    if (!pr || ev.pointerId !== pr.id) return;
    ev.preventDefault();
    if (pr.queued) return;
    if (pr.pan) {
      const a = this.scene.pick(pr.x, pr.y);
      const b = this.scene.pick(ev.clientX, ev.clientY);
      pr.x = ev.clientX;
      pr.y = ev.clientY;
      pr.moved ||= Math.hypot(ev.clientX - pr.x0, ev.clientY - pr.y0) > 4;
      if (a && b) this.setZoom(this.zoomK, { x: this.zoomAt.x + a.x - b.x, y: this.zoomAt.y + a.y - b.y });
      return;
    }
    if (pr.tapOnly) {
      if (Math.hypot(ev.clientX - pr.x, ev.clientY - pr.y) > 10) pr.moved = true;
      return;
    }
    if (!pr.moved) {
      if (Math.hypot(ev.clientX - pr.x, ev.clientY - pr.y) < 4) return;
      pr.moved = true;
      this.#beginTurn(pr.dir, pr.corner, 'drag');
      const W = this.sheet.width;
      const H = this.sheet.height;
      // Hold the corner where the pointer went down: the page does not jump.
      const mx = pr.dir > 0 ? pr.book.x : -pr.book.x;
      this.turn.offset = { x: W - mx, y: (pr.corner === 'top' ? H : 0) - pr.book.y };
      this.ui.canvas.classList.add('dragging');
      this.trail.clear();
    }
    const p = this.#bookPoint(ev);
    if (!p || !this.turn) return;
    const mx = pr.dir > 0 ? p.x : -p.x;
    this.cursor = { x: ev.clientX, y: ev.clientY };
    const a = this.#aim(ev.clientX, ev.clientY, { x: mx + this.turn.offset.x, y: p.y + this.turn.offset.y });
    this.turn.aimed = a;
    this.turn.corrections = 0;
    const q = { x: a.x + this.turn.bias.x, y: a.y + this.turn.bias.y };
    // When the move happened (the event's time, on performance.now()'s clock), not
    // when a busy main thread got to it.
    this.trail.add(ev.timeStamp || performance.now(), q.x, q.y);
    this.pendingMove = q;
    if (!this.inputFrame) this.inputFrame = requestAnimationFrame(() => this.#flushMove());
  }

  /**
   * The target rule of the model in force (models/core/pointer.hpp): the
   * survey's lens and height for cylinder and cone, the reachable target for
   * peel3d and the physical models; null for peel2d, which stays flat.
   */
  #targetRule() {
    const model = this.connection?.live ? this.serverModel : 'peel2d';
    if (!model || model === 'peel2d') return null;
    return model === 'cylinder' || model === 'cone' ? 'survey' : 'reach';
  }

  /**
   * The pointer to send so that the held corner is drawn under the cursor: the
   * model lifts the corner to its target's height, so the cursor's ray is cut
   * at that height, not at the book's plane (a few fixed-point steps: the
   * height depends on where the corner is). @p q: the plane's answer.
   */
  #aim(clientX, clientY, q) {
    const rule = this.#targetRule();
    const t = this.turn;
    if (!rule || !t) return q;
    const W = this.sheet.width;
    const H = this.sheet.height;
    let p = { ...q };
    for (let it = 0; it < 8; ++it) {
      const target = cornerTarget(W, H, p.x, p.y, t.corner, rule);
      const hit = this.scene.pickAt(clientX, clientY, target.z);
      if (!hit) return q;
      const want = { x: (t.dir > 0 ? hit.x : -hit.x) + t.offset.x, y: hit.y + t.offset.y };
      const dx = want.x - target.x;
      const dy = want.y - target.y;
      p = { x: p.x + dx, y: p.y + dy };
      if (Math.hypot(dx, dy) < 1e-5 * W) break;
    }
    return Number.isFinite(p.x) && Number.isFinite(p.y) ? p : q;
  }

  /**
   * Client (viewport) position of the turning page's held corner as drawn, or
   * null when no turn is drawn: the corner vertex of a grid pose, the target
   * of a flat one.
   */
  heldCornerClient() {
    const t = this.turn;
    if (!t || !t.drawn || !this.scene) return null;
    const r = this.ui.canvas.getBoundingClientRect();
    let s = null;
    if (this.lastPoseKind === 'grid') {
      const g = this.scene.gridMeshes;
      s = g && this.scene.leafVertex(g.nx - 1, t.corner === 'top' ? g.ny - 1 : 0);
    } else {
      const W = this.sheet.width;
      const H = this.sheet.height;
      const c = cornerTarget(W, H, t.pointer.x, t.pointer.y, t.corner, 'survey');
      s = this.scene.project(t.dir > 0 ? c.x : -c.x, c.y);
    }
    return s && { x: r.left + s.x, y: r.top + s.y };
  }

  /** Poses the newest pointer of a drag, once per animation frame; nothing if it has not moved. */
  #flushMove() {
    cancelAnimationFrame(this.inputFrame);
    this.inputFrame = 0;
    const q = this.pendingMove;
    this.pendingMove = null;
    const t = this.turn;
    if (!q || !t || t.animating) return;
    const eps = 1e-7 * this.sheet.width;
    if (Math.abs(q.x - t.pointer.x) <= eps && Math.abs(q.y - t.pointer.y) <= eps) return;
    this.#poseAt(q);
  }

  #pointerUp(ev, cancelled) {
    if (this.#pinch(ev, 'up')) return;
    const pr = this.press;
    if (!pr || ev.pointerId !== pr.id) return;
    this.press = null;
    if (pr.moved || cancelled) this.taps.forget();
    if (pr.pan) {
      if (!pr.moved && !cancelled) this.#tapped(ev, null);
      return;
    }
    if (pr.queued) {
      if (!cancelled && Math.abs(pr.book.x) > 0.8 * this.sheet.width) this.#requestTurn(pr.dir, 'click');
      return;
    }
    if (pr.tapOnly || (this.single && !pr.moved)) {
      if (cancelled || pr.moved) return;
      if (!this.single) {
        this.#tapped(ev, null);
        return;
      }
      // One page at a time: a tap on the right 40% of the framed page steps
      // forward, on its left 40% back (u: across it, 0 at its left edge).
      const W = this.sheet.width;
      const u = this.framed === 'right' ? pr.book.x / W : (pr.book.x + W) / W;
      const dir = u > 0.6 ? +1 : u < 0.4 ? -1 : 0;
      this.#tapped(ev, dir ? () => this.#requestTurn(dir, 'click') : null);
      return;
    }
    if (!pr.moved) {
      // A click or tap near the outer edge turns the page.
      if (cancelled) return;
      const edge = Math.abs(pr.book.x) > 0.8 * this.sheet.width;
      this.#tapped(ev, edge ? () => this.#requestTurn(pr.dir, 'click') : null);
      return;
    }
    if (!this.turn) return;
    this.#flushMove(); // the release is decided where the pointer was let go
    const t = this.turn;
    const c = constrainCorner(this.sheet.width, this.sheet.height, t.pointer.x,
      t.corner === 'top' ? this.sheet.height - t.pointer.y : t.pointer.y);
    // Past the spine the turn completes, short of it the page falls back; a
    // flick decides by its direction, and the turn carries on at its pace.
    const release = releaseTurn(c.x, this.trail.velocity(ev.timeStamp || performance.now()).x, this.sheet.width);
    this.trail.clear();
    this.#animate(!cancelled && release.complete, release.speed);
  }

  /**
   * A tap or click that did not drag: a second one soon after and near it
   * zooms in at it (or back out, zoomed in); otherwise @p action runs (a step
   * or a turn; null: none). By touch the action waits out the double tap's
   * window, so a double tap does not also turn the page. A mouse's action runs
   * at once, so two quick clicks at the edge turn two pages: a double click
   * zooms where a click does nothing (inside a page, or zoomed in).
   */
  #tapped(ev, action) {
    if (this.taps.tap(ev.timeStamp || performance.now(), ev.clientX, ev.clientY) === 'double') {
      clearTimeout(this.tapTimer);
      this.tapTimer = 0;
      this.tapAction = null;
      if (this.zoomK > 1) this.setZoom(1);
      else this.#zoomBy(DOUBLE_TAP_ZOOM, ev.clientX, ev.clientY);
      return;
    }
    if (!action) return;
    if (ev.pointerType !== 'touch') {
      this.taps.forget();
      action();
      return;
    }
    // A tap elsewhere while one waits: the first one's step is not lost.
    if (this.tapTimer) this.#runTap();
    this.tapAction = action;
    this.tapTimer = setTimeout(() => this.#runTap(), DOUBLE_TAP_MS);
  }

  #runTap() {
    clearTimeout(this.tapTimer);
    this.tapTimer = 0;
    const a = this.tapAction;
    this.tapAction = null;
    a?.();
  }

  #key(ev) {
    if (this.overview.isOpen) {
      // Its own buttons take Enter and Space; Escape closes it; no page turns under it.
      if (ev.key === 'Escape') {
        ev.preventDefault();
        this.closeOverview();
      }
      return;
    }
    // The model control keeps its own arrow keys.
    if (['SELECT', 'INPUT'].includes(ev.composedPath()[0]?.tagName)) return;
    const rtl = this.book?.direction === 'right-to-left';
    const map = {
      ArrowRight: rtl ? -1 : +1, ArrowLeft: rtl ? +1 : -1, PageDown: +1, PageUp: -1,
    };
    if (ev.key in map) {
      ev.preventDefault();
      this.#requestTurn(map[ev.key], 'keyboard');
    } else if ((ev.key === '+' || ev.key === '=' || ev.key === '-' || ev.key === '0') && !ev.ctrlKey && !ev.metaKey) {
      ev.preventDefault();
      if (ev.key === '0') this.setZoom(1);
      else this.#zoomBy(ev.key === '-' ? 1 / 1.5 : 1.5);
    } else if ((ev.key === 'f' || ev.key === 'F') && !ev.ctrlKey && !ev.metaKey && !ev.altKey) {
      ev.preventDefault();
      this.toggleFullscreen();
    } else if (ev.key === 'Home' || ev.key === 'End') {
      ev.preventDefault();
      if (!this.book) return;
      this.#abortTurn();
      this.queue = [];
      this.#setSpread(ev.key === 'Home' ? 0 : this.book.spreads.length - 1);
    }
  }
}

if (!customElements.get('page-turn-book')) customElements.define('page-turn-book', PageTurnBook);
