import fs from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import {
  CANONICAL_MESH_FORMAT,
  CANONICAL_TRIANGLE_COUNT,
  CANONICAL_VERTEX_COUNT,
  loadCanonicalFaceMesh,
  parseCanonicalFaceMesh,
  type FetchLike,
} from './canonicalMesh';

/** A structurally valid mesh file (geometry content is irrelevant to validation). */
function fakeMeshJson(overrides: Record<string, unknown> = {}): Record<string, unknown> {
  return {
    format: CANONICAL_MESH_FORMAT,
    version: 1,
    vertexCount: CANONICAL_VERTEX_COUNT,
    triangleCount: CANONICAL_TRIANGLE_COUNT,
    positionsCm: Array.from({ length: CANONICAL_VERTEX_COUNT * 3 }, (_, i) => i * 0.01),
    uvs: Array.from({ length: CANONICAL_VERTEX_COUNT * 2 }, () => 0.5),
    triangles: Array.from({ length: CANONICAL_TRIANGLE_COUNT * 3 }, (_, i) => i % CANONICAL_VERTEX_COUNT),
    ...overrides,
  };
}

function fakeFetch(body: unknown, ok = true, status = 200): FetchLike {
  return async () => ({ ok, status, json: async () => body });
}

describe('parseCanonicalFaceMesh', () => {
  it('accepts a valid file and returns typed arrays', () => {
    const mesh = parseCanonicalFaceMesh(fakeMeshJson());
    expect(mesh.positionsCm).toBeInstanceOf(Float32Array);
    expect(mesh.positionsCm.length).toBe(468 * 3);
    expect(mesh.uvs.length).toBe(468 * 2);
    expect(mesh.triangles).toBeInstanceOf(Uint16Array);
    expect(mesh.triangles.length).toBe(898 * 3);
  });

  it.each([
    ['format', { format: 'something-else' }, /format/],
    ['version', { version: 2 }, /version is 2/],
    ['vertexCount', { vertexCount: 478 }, /vertexCount is 478, expected 468/],
    ['triangleCount', { triangleCount: 900 }, /triangleCount is 900, expected 898/],
    ['positions length', { positionsCm: [1, 2, 3] }, /"positionsCm" has 3 numbers, expected 1404/],
    ['uv type', { uvs: 'nope' }, /"uvs" must be an array/],
    ['non-finite', { positionsCm: Array(1404).fill(null) }, /"positionsCm"\[0\] is not a finite number/],
    ['index range', { triangles: Array(2694).fill(468) }, /triangles\[0\] = 468 is not a vertex index/],
    ['fractional index', { triangles: Array(2694).fill(1.5) }, /not a vertex index/],
  ])('rejects a wrong %s with a clear Error', (_label, overrides, message) => {
    expect(() => parseCanonicalFaceMesh(fakeMeshJson(overrides), 'test.json')).toThrow(message);
  });

  it('rejects non-objects', () => {
    expect(() => parseCanonicalFaceMesh([])).toThrow(/expected a JSON object/);
    expect(() => parseCanonicalFaceMesh(null)).toThrow(/expected a JSON object/);
  });

  const realFile = path.resolve(__dirname, '../../../../public/models/canonical_face_mesh.json');
  it.skipIf(!fs.existsSync(realFile))('accepts the file setup writes (skipped until `npm run setup`)', () => {
    const mesh = parseCanonicalFaceMesh(JSON.parse(fs.readFileSync(realFile, 'utf8')));
    expect(mesh.vertexCount).toBe(468);
    // Nose tip (landmark 1) is the frontmost point of the canonical face.
    let maxZ = -Infinity;
    for (let i = 0; i < 468; i++) maxZ = Math.max(maxZ, mesh.positionsCm[3 * i + 2]);
    expect(mesh.positionsCm[3 * 1 + 2]).toBeGreaterThan(maxZ - 0.2);
  });
});

describe('loadCanonicalFaceMesh', () => {
  it('fetches and validates', async () => {
    const mesh = await loadCanonicalFaceMesh('/m.json', fakeFetch(fakeMeshJson()));
    expect(mesh.triangleCount).toBe(898);
  });

  it('reports HTTP errors with the status and a hint', async () => {
    await expect(loadCanonicalFaceMesh('/m.json', fakeFetch(null, false, 404))).rejects.toThrow(/\/m\.json: HTTP 404 \(has setup been run\?\)/);
  });

  it('reports network failures and bad JSON', async () => {
    await expect(loadCanonicalFaceMesh('/m.json', async () => Promise.reject(new Error('offline')))).rejects.toThrow(/could not be fetched \(offline\)/);
    const badJson: FetchLike = async () => ({ ok: true, status: 200, json: async () => Promise.reject(new SyntaxError('x')) });
    await expect(loadCanonicalFaceMesh('/m.json', badJson)).rejects.toThrow(/not valid JSON/);
  });

  it('rejects a served file with the wrong counts', async () => {
    await expect(loadCanonicalFaceMesh('/m.json', fakeFetch(fakeMeshJson({ vertexCount: 10 })))).rejects.toThrow(/vertexCount is 10/);
  });
});
