/**
 * DOM helpers for the cutout renderer: parsing artwork markup once, and attribute writers that
 * touch the DOM only when a value actually changed (style recalculation is the real per-frame cost,
 * and most channels are still most of the time).
 */

export const SVG_NS = 'http://www.w3.org/2000/svg';

/**
 * Parse SVG markup (children of an <svg>) into elements owned by `doc`. Strict XML parsing, so broken
 * custom artwork fails loudly at load instead of rendering half a face. Scripts, foreignObject,
 * event-handler attributes and non-fragment hrefs are stripped: artwork is data, never code.
 */
export function parseSvgFragment(doc: Document, markup: string, what: string): Element[] {
  const Parser = doc.defaultView?.DOMParser ?? globalThis.DOMParser;
  const parsed = new Parser().parseFromString(`<svg xmlns="${SVG_NS}">${markup}</svg>`, 'image/svg+xml');
  const err = parsed.getElementsByTagName('parsererror')[0];
  if (err !== undefined) {
    throw new Error(`Invalid SVG markup in ${what}: ${(err.textContent ?? '').trim().split('\n')[0]}`);
  }
  sanitize(parsed.documentElement);
  const out: Element[] = [];
  for (const child of Array.from(parsed.documentElement.children)) out.push(doc.importNode(child, true));
  return out;
}

function sanitize(root: Element): void {
  for (const el of Array.from(root.querySelectorAll('script, foreignObject'))) el.remove();
  for (const el of [root, ...Array.from(root.querySelectorAll('*'))]) {
    for (const attr of Array.from(el.attributes)) {
      const name = attr.name.toLowerCase();
      const isHref = name === 'href' || name === 'xlink:href';
      if (name.startsWith('on') || (isHref && !attr.value.trim().startsWith('#'))) el.removeAttribute(attr.name);
    }
  }
}

/** Rounds to a fixed grid before comparing, so sub-visible jitter causes no DOM write. */
function q(v: number, grid: number): number {
  return Math.round(v * grid) / grid;
}

/** Writes an element's `transform` as matrix(...) only when its quantised value changed. */
export class TransformWriter {
  private a = Number.NaN;
  private b = Number.NaN;
  private c = Number.NaN;
  private d = Number.NaN;
  private e = Number.NaN;
  private f = Number.NaN;

  constructor(readonly el: Element) {}

  /** Set matrix(a b c d e f); linear part quantised to 1e-3, translation to 0.01 px. */
  set(a: number, b: number, c: number, d: number, e: number, f: number): void {
    a = q(a, 1000); b = q(b, 1000); c = q(c, 1000); d = q(d, 1000); e = q(e, 100); f = q(f, 100);
    if (a === this.a && b === this.b && c === this.c && d === this.d && e === this.e && f === this.f) return;
    this.a = a; this.b = b; this.c = c; this.d = d; this.e = e; this.f = f;
    this.el.setAttribute('transform', `matrix(${a} ${b} ${c} ${d} ${e} ${f})`);
  }

  /** Set from a packed matrix buffer at offset `at`. */
  setFrom(m: Float64Array, at: number): void {
    this.set(m[at], m[at + 1], m[at + 2], m[at + 3], m[at + 4], m[at + 5]);
  }
}

/** Writes one attribute only when its string value changed. */
export class AttrWriter {
  private last: string | null = null;

  constructor(readonly el: Element, readonly name: string) {}

  set(value: string): void {
    if (value === this.last) return;
    this.last = value;
    this.el.setAttribute(this.name, value);
  }
}

/** Shows one child group of a set at a time (by artwork id) by toggling `display`. */
export class VariantSwitch<T extends { readonly el: Element }> {
  private currentId: string | null = null;
  readonly variants = new Map<string, T>();

  get current(): T | null {
    return this.currentId === null ? null : (this.variants.get(this.currentId) ?? null);
  }

  get currentIdOrNull(): string | null {
    return this.currentId;
  }

  add(id: string, variant: T): void {
    variant.el.setAttribute('display', 'none');
    this.variants.set(id, variant);
  }

  /** Show `id` (null hides all); ids without a variant hide all too. */
  show(id: string | null): void {
    if (id === this.currentId) return;
    const prev = this.current;
    if (prev !== null) prev.el.setAttribute('display', 'none');
    this.currentId = id;
    const next = this.current;
    if (next !== null) next.el.removeAttribute('display');
  }
}

/** Read a numeric data-* attribute, with a default when absent or not a number. */
export function numAttr(el: Element, name: string, fallback: number): number {
  const raw = el.getAttribute(name);
  const v = raw === null ? Number.NaN : Number(raw);
  return Number.isFinite(v) ? v : fallback;
}
