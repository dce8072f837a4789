/**
 * The layer rules of the web app, enforced rather than remembered (testing/importGraph.ts): the
 * real source keeps them, and a fixture with one deliberate bad import of each kind breaks them.
 */
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { layerViolations, readGraph } from './testing/importGraph';

const SRC = import.meta.dirname;

function fixture(files: Record<string, string>): string {
  const root = fs.mkdtempSync(path.join(os.tmpdir(), 'mimic-layers-'));
  for (const [rel, text] of Object.entries(files)) {
    fs.mkdirSync(path.dirname(path.join(root, rel)), { recursive: true });
    fs.writeFileSync(path.join(root, rel), text);
  }
  return root;
}

describe('the import graph of web/src', () => {
  const graph = readGraph(SRC);

  it('is read whole: every folder, with its imports', () => {
    const folders = new Set(graph.map((s) => s.file.split('/')[0]));
    for (const f of ['app', 'ui', 'inference', 'classify', 'features', 'geometry', 'rig', 'smoothing', 'takes', 'expressions', 'session', 'characters']) expect(folders).toContain(f);
    const worker = graph.find((s) => s.file === 'inference/tracker.worker.ts')!;
    expect(worker.imports).toContain('inference/pipeline.ts');
    expect(graph.find((s) => s.file === 'characters/mesh/mochiCharacter.ts')!.packages).toContain('three');
  });

  it('keeps its layers: pure folders, three.js in characters/mesh only, app/ and ui/ on top, no cycles', () => {
    expect(layerViolations(graph)).toEqual([]);
  });
});

describe('layerViolations', () => {
  it('reports each kind of bad import in a fixture', () => {
    const root = fixture({
      'app/session.ts': 'export const session = 1;\n',
      'ui/Panel.tsx': "import { session } from '../app/session';\nexport const panel = session;\n",
      // A lower folder reaching up into app/ and ui/.
      'takes/recorder.ts': "import { session } from '../app/session';\nimport { panel } from '../ui/Panel';\nexport const r = session + panel;\n",
      // A pure folder with three.js, React, the DOM, and an import of a non-pure folder.
      'features/crop.ts': "import * as THREE from 'three';\nimport React from 'react';\nimport { r } from '../takes/recorder';\nexport const c = () => new OffscreenCanvas(1, 1) && THREE && React && r;\n",
      // A word in a comment or a string is not a use.
      'geometry/clean.ts': "// draws on the document\nexport const note = 'the window of the frame';\n",
      // three.js outside characters/mesh.
      'characters/cutout/svg.ts': "import { Vector3 } from 'three';\nexport const v = new Vector3();\n",
      'characters/mesh/ok.ts': "import { Mesh } from 'three';\nexport const m = Mesh;\n",
      // A type-only cycle between two files, and the folder cycle it makes.
      'inference/frame.ts': "import type { Rec } from '../classify/rec';\nexport interface Frame { r: Rec }\n",
      'classify/rec.ts': "import type { Frame } from '../inference/frame';\nexport interface Rec { f?: Frame }\n",
    });
    const v = layerViolations(readGraph(root));
    const has = (re: RegExp) => expect(v.some((line) => re.test(line)), `${re} in\n${v.join('\n')}`).toBe(true);
    has(/^takes\/recorder\.ts: imports app\/session\.ts \(nothing below app\/ and ui\/ imports them\)/);
    has(/^takes\/recorder\.ts: imports ui\/Panel\.tsx/);
    has(/^features\/crop\.ts: imports three \(a pure folder/);
    has(/^features\/crop\.ts: imports react \(a pure folder/);
    has(/^features\/crop\.ts: uses OffscreenCanvas/);
    has(/^features\/crop\.ts: imports takes\/recorder\.ts \(a pure folder imports only/);
    has(/^characters\/cutout\/svg\.ts: imports three \(only characters\/mesh imports three\.js\)/);
    has(/^classify\/rec\.ts: imports inference\/frame\.ts \(a pure folder/);
    has(/^import cycle between files: classify\/rec\.ts → inference\/frame\.ts/);
    has(/^import cycle between folders classify, inference:/);
    expect(v.filter((line) => line.startsWith('geometry/') || line.startsWith('characters/mesh/') || line.startsWith('ui/'))).toEqual([]);
  });
});
