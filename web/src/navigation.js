/**
 * @file Where the reader is, in words and in the URL: the page count shown in
 * the toolbar, the page box's input (a page number or a label), and the
 * `#page=` fragment that opens a book at a page and follows the reader's
 * turns. Pure: no DOM; runs in node for the unit tests.
 *
 * Pages are 0-based indices into book.pages here; what a reader types and
 * reads is 1-based (the n-th image) or the canvas label.
 */

/**
 * The toolbar's count for @p spread of @p book: "Page 1 of 37", "Pages 2–3 of
 * 37". Where the labels are not the pages' positions (a fold-out without a
 * number, a preface in roman numerals), the positions follow in brackets, so
 * the count at the end of the book reads right: "Pages 35–36 (36–37 of 37)".
 */
export function pageCountText(book, spread) {
  const n = book.pages.length;
  const labels = spread.pages.map((p) => book.pages[p].label ?? String(p + 1));
  const ordinals = spread.pages.map((p) => String(p + 1));
  const word = spread.pages.length > 1 ? 'Pages' : 'Page';
  const same = labels.every((l, k) => l === ordinals[k]);
  return same
    ? `${word} ${labels.join('–')} of ${n}`
    : `${word} ${labels.join('–')} (${ordinals.join('–')} of ${n})`;
}

const normal = (s) => String(s).trim().toLowerCase().replace(/\s+/g, ' ');

/**
 * The page a reader means by @p text: a canvas label (exactly, ignoring case
 * and spacing; labels win, so a book whose pages are labelled "1", "2", … by
 * the printer's numbering opens where the printed number says), else a
 * 1-based position. null when neither matches.
 */
export function findPage(book, text) {
  const want = normal(text ?? '');
  if (!want) return null;
  const byLabel = book.pages.findIndex((p) => p.label !== undefined && normal(p.label) === want);
  if (byLabel >= 0) return byLabel;
  if (/^\d+$/.test(want)) {
    const k = Number(want) - 1;
    if (k >= 0 && k < book.pages.length) return k;
  }
  return null;
}

/**
 * The page a URL fragment asks for: `#page=N` or `#page=<label>` (URI-encoded),
 * among other `&`-separated parameters. null when it names none or no page.
 */
export function pageFromFragment(book, hash) {
  const h = String(hash ?? '').replace(/^#/, '');
  for (const part of h.split('&')) {
    const eq = part.indexOf('=');
    if (eq < 0 || part.slice(0, eq) !== 'page') continue;
    let value;
    try {
      value = decodeURIComponent(part.slice(eq + 1).replace(/\+/g, ' '));
    } catch {
      return null;
    }
    return findPage(book, value);
  }
  return null;
}

/**
 * @p hash with its `page=` parameter set to page @p index (its label where the
 * label is unique and a URL can carry it plainly, else its position), the
 * other parameters kept.
 */
export function fragmentWithPage(book, hash, index) {
  const page = book.pages[index];
  const label = page?.label;
  const unique = label !== undefined && findPage(book, label) === index && /^[\w.-]+$/.test(label);
  const value = unique ? label : String(index + 1);
  const parts = String(hash ?? '').replace(/^#/, '').split('&').filter((p) => p && !p.startsWith('page='));
  return `#${[`page=${encodeURIComponent(value)}`, ...parts].join('&')}`;
}
