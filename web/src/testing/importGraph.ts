/**
 * The web app's import graph, read from the source files, and the layer rules it must keep
 * (checked by web/src/layers.test.ts under `npm test`):
 * - the pure folders (geometry, features, classify, smoothing, rig) run in workers, Node and
 *   tests: they import only each other, never React or three.js, and touch no DOM;
 * - only characters/mesh imports three.js;
 * - app/ and ui/ are the top: nothing else imports them;
 * - no import cycle, between files (type-only imports count) or between folders.
 * Test files are not part of the graph (they may reach anything).
 */
import fs from 'node:fs';
import path from 'node:path';

export const PURE_FOLDERS = ['geometry', 'features', 'classify', 'smoothing', 'rig'] as const;
export const TOP_FOLDERS = ['app', 'ui'] as const;
const THREE_FOLDER = 'characters/mesh';
const DOM_GLOBALS = /\b(document|window|navigator|localStorage|OffscreenCanvas|HTMLElement|HTMLCanvasElement|HTMLVideoElement|CanvasRenderingContext2D|ImageBitmap|VideoFrame|requestAnimationFrame)\b/;
const SPECIFIER = /(?:import|export)\s[^;]*?from\s*['"]([^'"]+)['"]|import\s*\(\s*['"]([^'"]+)['"]\s*\)|new URL\(\s*['"]([^'"]+)['"]/g;

export interface SourceFile {
  /** Path relative to the root, with forward slashes. */
  readonly file: string;
  /** Files of the graph it imports (relative paths). */
  readonly imports: readonly string[];
  /** Bare package specifiers it imports ('three', 'react', 'three/examples/…'). */
  readonly packages: readonly string[];
  /** Its code without comments and string contents (for the DOM check). */
  readonly code: string;
}

const isSource = (name: string) => /\.(ts|tsx)$/.test(name) && !/\.test\.tsx?$/.test(name) && !name.endsWith('.d.ts');

const COMMENT_OR_STRING = /\/\*[\s\S]*?\*\/|\/\/[^\n]*|'(?:\\.|[^'\\\n])*'|"(?:\\.|[^"\\\n])*"|`(?:\\.|[^`\\])*`/g;

/** Comments removed (strings kept, so a `//` inside one is not a comment). */
export function stripComments(src: string): string {
  return src.replace(COMMENT_OR_STRING, (m) => (m.startsWith('/') ? ' ' : m));
}

/** Comments and the contents of strings and templates removed, so a word in prose is not a use. */
export function stripCommentsAndStrings(src: string): string {
  return src.replace(COMMENT_OR_STRING, (m) => (m.startsWith('/') ? ' ' : m[0] + m[0]));
}

/** Every source file under `root` with what it imports. */
export function readGraph(root: string): SourceFile[] {
  const files: string[] = [];
  const walk = (dir: string) => {
    for (const e of fs.readdirSync(dir, { withFileTypes: true })) {
      const p = path.join(dir, e.name);
      if (e.isDirectory()) walk(p);
      else if (isSource(e.name)) files.push(p);
    }
  };
  walk(root);
  const rel = (p: string) => path.relative(root, p).split(path.sep).join('/');
  return files.map((f) => {
    const raw = fs.readFileSync(f, 'utf8');
    const src = stripComments(raw);
    const imports = new Set<string>();
    const packages = new Set<string>();
    for (const m of src.matchAll(SPECIFIER)) {
      const spec = (m[1] ?? m[2] ?? m[3])?.replace(/\?.*$/, '');
      if (!spec) continue;
      if (!spec.startsWith('.')) {
        packages.add(spec);
        continue;
      }
      const base = path.resolve(path.dirname(f), spec);
      const hit = [base, `${base}.ts`, `${base}.tsx`, path.join(base, 'index.ts')].find((c) => fs.existsSync(c) && fs.statSync(c).isFile());
      if (hit && isSource(path.basename(hit))) imports.add(rel(hit));
    }
    return { file: rel(f), imports: [...imports], packages: [...packages], code: stripCommentsAndStrings(raw) };
  });
}

const folderOf = (file: string) => (file.includes('/') ? file.split('/')[0] : '.');
const inFolder = (file: string, folder: string) => file.startsWith(`${folder}/`);

/** Cycles among `nodes` (strongly connected components of more than one node, or a self-loop). */
function cycles(nodes: readonly string[], next: (n: string) => Iterable<string>): string[][] {
  let index = 0;
  const idx = new Map<string, number>();
  const low = new Map<string, number>();
  const stack: string[] = [];
  const on = new Set<string>();
  const out: string[][] = [];
  const visit = (v: string) => {
    idx.set(v, index);
    low.set(v, index++);
    stack.push(v);
    on.add(v);
    for (const w of next(v)) {
      if (!idx.has(w)) {
        visit(w);
        low.set(v, Math.min(low.get(v)!, low.get(w)!));
      } else if (on.has(w)) low.set(v, Math.min(low.get(v)!, idx.get(w)!));
    }
    if (low.get(v) === idx.get(v)) {
      const c: string[] = [];
      let w: string;
      do {
        w = stack.pop()!;
        on.delete(w);
        c.push(w);
      } while (w !== v);
      if (c.length > 1 || [...next(v)].includes(v)) out.push(c.sort());
    }
  };
  for (const n of nodes) if (!idx.has(n)) visit(n);
  return out;
}

/** Every broken rule, one readable line each (empty: the graph keeps its layers). */
export function layerViolations(graph: readonly SourceFile[]): string[] {
  const out: string[] = [];
  const pure = (f: string) => PURE_FOLDERS.some((d) => inFolder(f, d));
  const top = (f: string) => TOP_FOLDERS.some((d) => inFolder(f, d));
  for (const s of graph) {
    for (const p of s.packages) {
      const name = p.split('/')[0];
      if (pure(s.file) && (name === 'react' || name === 'react-dom' || name === 'three')) out.push(`${s.file}: imports ${p} (a pure folder: no React, no three.js)`);
      if (name === 'three' && !inFolder(s.file, THREE_FOLDER)) out.push(`${s.file}: imports ${p} (only ${THREE_FOLDER} imports three.js)`);
    }
    for (const t of s.imports) {
      if (pure(s.file) && !pure(t)) out.push(`${s.file}: imports ${t} (a pure folder imports only ${PURE_FOLDERS.join(', ')})`);
      if (!top(s.file) && top(t)) out.push(`${s.file}: imports ${t} (nothing below ${TOP_FOLDERS.join('/ and ')}/ imports them)`);
    }
    if (pure(s.file)) {
      const m = DOM_GLOBALS.exec(s.code);
      if (m) out.push(`${s.file}: uses ${m[1]} (a pure folder runs in workers, Node and tests: no DOM)`);
    }
  }
  const byFile = new Map(graph.map((s) => [s.file, s]));
  for (const c of cycles([...byFile.keys()], (f) => byFile.get(f)?.imports ?? [])) out.push(`import cycle between files: ${c.join(' → ')}`);
  const folderEdges = new Map<string, Set<string>>();
  for (const s of graph) {
    for (const t of s.imports) {
      const a = folderOf(s.file);
      const b = folderOf(t);
      if (a !== b && a !== '.' && b !== '.') (folderEdges.get(a) ?? folderEdges.set(a, new Set()).get(a)!).add(b);
    }
  }
  for (const c of cycles([...folderEdges.keys()], (d) => folderEdges.get(d) ?? [])) {
    const arrows = graph.flatMap((s) => s.imports.filter((t) => c.includes(folderOf(s.file)) && c.includes(folderOf(t)) && folderOf(s.file) !== folderOf(t)).map((t) => `${s.file} → ${t}`));
    out.push(`import cycle between folders ${c.join(', ')}: ${arrows.slice(0, 6).join('; ')}${arrows.length > 6 ? '; …' : ''}`);
  }
  return out;
}
